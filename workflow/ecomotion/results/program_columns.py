"""The columns of the robot programs' replay table: per format and piece of the cycle, and the cycle.

Kept beside :mod:`ecomotion.results.columns` (which lists it in its ``TABLES``) so that neither module
grows past its size; written by the job export_program (:mod:`ecomotion.export.program`).
"""

from __future__ import annotations

from .table import table as _table

REPLAY = _table(
    "program/ce<c_e>/replay.parquet",
    ("c_e", "float", "the weight of the cycle's motions (the optimised motion at it, else the velocity-tuned); empty for the allocation at takt (program/takt: each segment's weight or time bound in the file's metadata)"),
    ("format", "str", "rapid (ABB RAPID, MoveAbsJ \\T), urscript (servoj stream) or ros2 (trajectory_msgs/JointTrajectory)"),
    ("piece", "int", "the piece of the cycle's timeline (0, 1, ...; -1: the whole cycle)"),
    ("block", "int", "its block: the segment it belongs to (a wait: the segment after it; -1: the whole cycle)"),
    ("segment", "str", "the segment (seg00, ...; empty for the whole cycle)"),
    ("kind", "str", "move, approach, weld, depart or wait; cycle for the whole cycle"),
    ("label", "str", "the move (from -> to), the weld, or where the robot waits"),
    ("method", "str", "optimized, velocity_tuned or time_bounded (the motion's), standing (weld dwell, wait)"),
    ("start_s", "float", "the piece's planned start in the cycle [s]"),
    ("planned_s", "float", "its planned duration (the whole cycle's for the cycle row) [s]"),
    ("replayed_s", "float", "its duration as the controller runs the program [s]"),
    ("stretch", "float", "replayed_s / planned_s as the program times it: 1, or RAPID's moves of the piece slowed (\\T times this) so that the replay holds the limits; the cycle row: the largest [-]"),
    ("targets", "int", "what the program gives the controller for it: servoj setpoints, MoveAbsJ targets, trajectory points"),
    ("move_s", "float", "the time per setpoint, MoveAbsJ move or point (median) [s]"),
    ("deviation_rad", "float", "largest joint deviation of the replay from the planned motion (1 ms samples and the program's knots; servoj: at its setpoints) [rad]"),
    ("tolerance_rad", "float", "the deviation the format allows at deviation_joint: ROS 2 and URScript their settings, RAPID the interpolation bound of the piece's plan at the shortest moves (program.rapid.min_move_s); the cycle row: the largest [rad]"),
    ("deviation_joint", "str", "the joint of the largest deviation"),
    ("deviation_at_s", "float", "where in the piece [s]"),
    ("tcp_deviation_m", "float", "largest distance of the replay's TCP from the planned TCP [m]"),
    ("min_clearance_m", "float", "smallest clearance of the replay, sampled every 1 mm of robot motion (the tip's contact exempt at the welds, as the moves') [m]"),
    ("clearance_pair", "str", "the two closest bodies there"),
    ("clearance_samples", "int", "clearance queries of the replay [-]"),
    ("velocity_ratio", "float", "largest |qd| / qd_max of the replay [-]"),
    ("torque_ratio", "float", "largest |u| / u_max of the replay (RNEA with the drive model) [-]"),
    ("torque_rate_ratio", "float", "largest |rate| / rho of the replay's gearbox torque at the planned profile's times (empty without a limit) [-]"),
    ("status", "str", "ok (replayed within the tolerance, clearance and limits held) or refused"),
    ("reason", "str", "why it was refused (empty otherwise); the cycle row names the first refused piece"),
)
