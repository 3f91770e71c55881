"""The columns of the tracking tables: per motion, controller and arm, the gain schedules, per station.

Kept beside :mod:`ecomotion.results.columns` (which lists them in its ``TABLES``) so that neither
module grows past its size; the same conventions (joint patterns ``q*_rad``; ``k*_q*`` is ``k1_q1``,
``k1_q2``, ... row by row of the gain matrix).
"""

from __future__ import annotations

from .table import table as _table

TRACKING = _table(
    "tracking/ce<c_e>/tracking.parquet",
    ("segment", "int", "segment index in the cycle"),
    ("c_e", "float", "energy weight of the tracked (optimised) motion"),
    ("motion_status", "str", "the optimised motion file's status (converged, ..., fallback: the velocity-tuned motion)"),
    ("controller", "str", "lqr (time-varying LQR and feedforward) or pd (per-joint PD and feedforward)"),
    ("perturbation", "str", "the simulated arm: nominal, heavy, light (extremes), corner+-..., mc000, ..."),
    ("payload_mass_factor", "float", "payload mass of the arm over the station file's [-]"),
    ("com_shift_m", "float", "length of the payload's centre-of-mass shift [m]"),
    ("friction_factor", "float", "viscous and Coulomb friction over the drive model's [-]"),
    ("rotor_inertia_factor", "float", "rotor inertia over the drive model's [-]"),
    ("delay_periods", "int", "feedback delay in controller periods"),
    ("status", "str", "ok (simulated), diverged (a joint error beyond 0.5 rad) or no_motion"),
    ("reason", "str", "why there is no simulation (empty otherwise)"),
    ("travel_time_s", "float", "duration of the planned motion [s]"),
    ("max_joint_deviation_rad", "float", "largest |q - q_planned| over joints and controller instants [rad]"),
    ("deviation_joint", "int", "the joint of that deviation (1-based)"),
    ("max_tcp_deviation_m", "float", "largest distance of the tracked TCP from the planned one at the same time [m]"),
    ("max_tcp_deviation_t_s", "float", "when it is largest [s]"),
    ("end_tcp_deviation_m", "float", "TCP deviation at the end of the planned motion [m]"),
    ("planned_clearance_m", "float", "smallest clearance of the planned motion, sampled every 1 mm of robot motion [m]"),
    ("min_clearance_m", "float", "smallest clearance of the tracked motion (end hold included), every 1 mm [m]"),
    ("clearance_loss_m", "float", "planned_clearance_m - min_clearance_m [m]"),
    ("min_clearance_t_s", "float", "when the tracked clearance is smallest [s]"),
    ("closest_pair", "str", "the two closest bodies there"),
    ("clearance_required_m", "float", "the clearance d_c the motion was planned with [m]"),
    ("clearance_samples", "int", "clearance evaluations of the tracked motion"),
    ("saturated_periods", "int", "controller periods in which a joint's torque was clipped to u_max"),
    ("simulation_time_s", "float", "wall time of the simulation and its measurement [s]"),
    ("worst_clearance_m", "float", "smallest tracked clearance of the segment and controller over all arms [m]"),
    ("min_clearance_allowed_m", "float", "settings.tracking.min_clearance_m [m]"),
    ("verdict", "str", "ok, or flagged / refused (settings.tracking.on_violation): worst_clearance_m below it"),
)
GAINS = _table(
    "tracking/ce<c_e>/gains.parquet",
    ("segment", "int", "segment index in the cycle"),
    ("k", "int", "controller instant (t = k T)"),
    ("t_s", "float", "its time [s]"),
    ("q*_rad", "float", "the reference's joint positions [rad]"),
    ("qd*_rad_s", "float", "the reference's joint velocities [rad/s]"),
    ("u_ff*_nm", "float", "the feedforward torques (nominal inverse dynamics) [Nm]"),
    ("k*_q*", "float", "LQR gain of joint i's torque on joint j's position error [Nm/rad]"),
    ("k*_qd*", "float", "LQR gain of joint i's torque on joint j's velocity error [Nm s/rad]"),
)
TRACKING_STATION = _table(
    "report/tracking.parquet",
    ("c_e", "float", "energy weight"),
    ("controller", "str", "lqr or pd"),
    ("segments", "int", "segments tracked"),
    ("arms", "int", "simulated arms (perturbations, the nominal one included)"),
    ("max_tcp_deviation_m", "float", "largest TCP deviation over segments and arms [m]"),
    ("max_joint_deviation_rad", "float", "largest joint deviation over segments and arms [rad]"),
    ("planned_clearance_m", "float", "smallest planned clearance over the segments [m]"),
    ("worst_clearance_m", "float", "smallest tracked clearance over segments and arms [m]"),
    ("worst_segment", "int", "the segment of it"),
    ("worst_perturbation", "str", "the arm of it"),
    ("clearance_required_m", "float", "d_c [m]"),
    ("margin_m", "float", "worst_clearance_m - d_c: negative where the tracked motion comes closer than d_c [m]"),
    ("below_dc", "int", "segments whose worst tracked clearance is below d_c"),
    ("flagged", "int", "segments flagged or refused (worst tracked clearance below min_clearance_allowed_m)"),
    ("refused", "int", "of those, segments refused (settings.tracking.on_violation refuse)"),
    ("min_clearance_allowed_m", "float", "settings.tracking.min_clearance_m [m]"),
    ("saturated_periods", "int", "controller periods with a clipped torque, all segments and arms"),
    ("diverged", "int", "simulations that diverged"),
)
