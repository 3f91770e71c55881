"""The columns of every table the workflow writes: name, type and meaning, each table in one place.

A :class:`Table` makes every row of its table, the ok and the failed ones alike
(:meth:`Table.row`): the columns in their order, a value missing from a failed row filled in by
its type (NaN for a measurement, 0 for a count, "" for text, False for a flag), an unknown
name refused. The README lists the same columns (a test compares them). Joint columns are
patterns: ``q*_rad`` is ``q1_rad``, ``q2_rad``, ... in the robot's joint order.

Nothing here imports pandas or pyarrow: the segment jobs write their rows with pyarrow
(:mod:`ecomotion.io`), the report jobs with pandas.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

KINDS = {"int": 0, "float": math.nan, "bool": False, "str": ""}  # the value of a column a row leaves out


@dataclass(frozen=True)
class Column:
    name: str
    kind: str  # int, float, bool, str
    meaning: str


@dataclass(frozen=True)
class Table:
    """The columns of one table, in order."""

    name: str
    columns: tuple[Column, ...]

    @property
    def names(self) -> list[str]:
        return [c.name for c in self.columns]

    @property
    def meanings(self) -> dict[str, str]:
        return {c.name: c.meaning for c in self.columns}

    def row(self, **values) -> dict:
        """One row with every column, in order; what ``values`` leave out is filled in by its type."""
        unknown = set(values) - set(self.names)
        if unknown:
            raise KeyError(f"{self.name}: no column {', '.join(sorted(unknown))}")
        return {c.name: _cast(c.kind, values[c.name]) if c.name in values else KINDS[c.kind] for c in self.columns}


def _cast(kind: str, v):
    if kind == "float":
        return float(v)
    if kind == "int":
        return int(v)
    if kind == "bool":
        return bool(v)
    return str(v)


def _table(name: str, *cols: tuple[str, str, str]) -> Table:
    return Table(name, tuple(Column(*c) for c in cols))


# -- per segment (the jobs plan_path, tune_velocity, solve_ocp) ------------------------------------
PLAN_STATS = _table(
    "plan_path/segNN_stats.parquet, plan_summary.parquet",
    ("segment", "int", "segment index in the cycle (0: home to the first weld)"),
    ("clearance_required_m", "float", "the clearance d_c the path keeps [m]"),
    ("status", "str", "ok or failed"),
    ("reason", "str", "why planning failed (empty otherwise)"),
    ("vertices", "int", "vertices of the path [-]"),
    ("straight", "bool", "the straight line between the end points is the path"),
    ("planner", "str", "the OMPL planner run (or straight)"),
    ("min_clearance_m", "float", "smallest clearance at the certified checks of the path [m]"),
    ("length_rad", "float", "length of the path in joint space [rad]"),
    ("checks", "int", "clearance checks of the edge certificates [-]"),
    ("planning_time_s", "float", "wall time of the planner [s]"),
    ("simplify_time_s", "float", "wall time of simplification and pull-tight [s]"),
    ("time_limited", "str", "planning or simplification if it stopped at its time limit (empty otherwise)"),
)
TUNING_SUMMARY = _table(
    "tune_velocity/segNN/ce<c_e>_summary.parquet, tuning_summary.parquet",
    ("segment", "int", "segment index in the cycle"),
    ("c_e", "float", "energy weight [1/(N^2 m^2)]"),
    ("method", "str", "velocity_tuned"),
    ("status", "str", "ok (verified) or failed"),
    ("reason", "str", "why it failed (empty otherwise)"),
    ("travel_time_s", "float", "duration of the motion [s]"),
    ("energy_nm2s", "float", "integral of u^T u dt, midpoint rule [N^2 m^2 s]"),
    ("objective", "float", "J = travel time + sum h c_e u^T u [s]"),
    ("peak_velocity_ratio", "float", "largest |qd| / qd_max, 1 ms samples [-]"),
    ("peak_torque_ratio", "float", "largest |u| / u_max, 1 ms samples with RNEA torques [-]"),
    ("min_clearance_m", "float", "smallest clearance of the continuous motion's certificate [m]"),
    ("phases", "int", "phases of the trajectory (pieces of the path) [-]"),
    ("grid_points", "int", "grid points of all cone programs [-]"),
    ("iterations", "int", "interior-point iterations of all cone programs [-]"),
    ("solve_time_s", "float", "wall time of the solve [s]"),
    ("solver_status", "str", "optimal, acceptable, or the cone program's failure (not_solved: no solve ran)"),
)
OCP_SUMMARY = _table(
    "solve_ocp/segNN/ce<c_e>_summary.parquet, ocp_summary.parquet",
    ("segment", "int", "segment index in the cycle"),
    ("c_e", "float", "energy weight [1/(N^2 m^2)]"),
    ("method", "str", "optimized"),
    ("status", "str", "converged, max_iterations, stalled, fallback or failed"),
    ("reason", "str", "why it fell back or failed (empty otherwise)"),
    ("travel_time_s", "float", "duration of the motion [s]"),
    ("energy_nm2s", "float", "integral of u^T u dt, midpoint rule [N^2 m^2 s]"),
    ("objective", "float", "J of the result [s]"),
    ("start_objective", "float", "J of the velocity-tuned start [s]"),
    ("peak_velocity_ratio", "float", "largest |qd| / qd_max, 1 ms samples [-]"),
    ("peak_torque_ratio", "float", "largest |u| / u_max, 1 ms samples with RNEA torques [-]"),
    ("min_clearance_m", "float", "smallest clearance of the continuous motion's certificate [m]"),
    ("phases", "int", "phases of the trajectory [-]"),
    ("iterations", "int", "trust-region iterations (accepted steps) [-]"),
    ("rejected", "int", "rejected trust-region steps [-]"),
    ("solver_iterations", "int", "IPOPT iterations of all subproblems [-]"),
    ("regularization_share", "float", "share of the torque regularisation in the solved objective [-]"),
    ("solve_time_s", "float", "wall time of the iteration [s]"),
    ("stretch", "float", "uniform time stretch applied so that the limits hold densely [-]"),
)
PATH = _table(
    "plan_path/segNN.parquet",
    ("vertex", "int", "vertex index along the path"),
    ("q*_rad", "float", "joint positions of the vertex [rad] (m for a prismatic joint)"),
    ("clearance_m", "float", "clearance phi at the vertex [m]"),
)
TRAJECTORY = _table(
    "tune_velocity/segNN/ce<c_e>.parquet, solve_ocp/segNN/ce<c_e>.parquet",
    ("node", "int", "node index"),
    ("t_s", "float", "time of the node [s]"),
    ("phase", "int", "phase the node belongs to (the last node: the last phase)"),
    ("h_s", "float", "interval duration of the node's phase [s]"),
    ("q*_rad", "float", "joint positions [rad]"),
    ("qd*_rad_s", "float", "joint velocities [rad/s]"),
    ("qdd*_rad_s2", "float", "joint accelerations of the interval starting at the node (empty on the last) [rad/s^2]"),
    ("u*_nm", "float", "joint torques of that interval, at its midpoint [Nm]"),
)

# -- per station (report_station) and over all stations (summarize_stations) ------------------------
SEGMENTS = _table(
    "report/segments.parquet",
    ("segment", "int", "segment index in the cycle (0: home to the first weld)"),
    ("start", "str", "name of the start point (home or a weld)"),
    ("end", "str", "name of the end point"),
    ("c_e", "float", "energy weight in J = integral of (1 + c_e u^T u) dt [1/(N^2 m^2)]"),
    ("method", "str", "velocity_tuned (step ii) or optimized (step iii)"),
    ("status", "str", "ok (velocity tuned); converged, max_iterations, stalled or fallback (optimised); failed"),
    ("valid", "bool", "the trajectory exists and passed every check with its method's own result"),
    ("fallback", "bool", "optimised row whose motion is the velocity-tuned one (the optimisation failed a check)"),
    ("reason", "str", "why a segment failed or fell back (empty otherwise)"),
    ("travel_time_s", "float", "duration of the motion [s]"),
    ("energy_nm2s", "float", "the paper's energy measure, integral of u^T u dt (midpoint rule) [N^2 m^2 s]"),
    ("electrical_energy_j", "float", "electrical energy estimate of the motor model (ecomotion/energy.py) [J]"),
    ("copper_loss_j", "float", "of which copper losses in the motor windings [J]"),
    ("objective", "float", "J = travel time + sum h c_e u^T u [s]"),
    ("min_clearance_m", "float", "smallest clearance phi along the continuous motion (certified checks) [m]"),
    ("peak_velocity_ratio", "float", "largest |qd| / qd_max over the motion and the joints (1 ms samples) [-]"),
    ("peak_torque_ratio", "float", "largest |u| / u_max over the motion and the joints (1 ms samples, RNEA) [-]"),
    ("wrist_travel_rad", "float",
     "angle travelled by the wrist joints 4-6 together, integral of |qd| dt (empty for robots with fewer than 6 joints) [rad]"),
    ("wrist_reversals", "float",
     "direction reversals of the wrist joints 4-6 together (sign changes of qd at the nodes, ignoring |qd| below 0.1 % of its limit) [-]"),
    ("phases", "int", "number of phases (linear pieces of the planned path) [-]"),
    ("path_vertices", "int", "vertices of the planned path [-]"),
    ("iterations", "int",
     "solver iterations (the cone program's for velocity tuning; accepted trust-region steps for the optimisation) [-]"),
    ("rejected", "int", "optimised rows: trust-region steps rejected (certificate failed or objective increased) [-]"),
    ("solver_iterations", "int", "optimised rows: iterations of the subproblem solver (IPOPT) over all steps [-]"),
    ("stretch", "float",
     "optimised rows: uniform time stretch applied after the iteration so that the limits hold densely (1: none) [-]"),
    ("solve_time_s", "float", "wall time of the solve [s]"),
)
STATION = _table(
    "report/station.parquet",
    ("c_e", "float", "energy weight [1/(N^2 m^2)]"),
    ("method", "str", "velocity_tuned or optimized"),
    ("segments", "int", "segments in the cycle [-]"),
    ("complete", "bool",
     "every segment and every approach/depart move has a trajectory (the sums cover the whole cycle)"),
    ("failed", "int", "segments without a trajectory [-]"),
    ("fallbacks", "int", "optimised segments that fell back to the velocity-tuned motion [-]"),
    ("cycle_travel_time_s", "float",
     "travel time between the welds, summed over the segments (depart point to the next approach point) [s]"),
    ("approach_depart_time_s", "float",
     "approach and depart moves of all welds, time-optimal (c_e = 0), the same on every row [s]"),
    ("approach_depart_failed", "int", "approach and depart moves without a verified trajectory [-]"),
    ("process_time_s", "float",
     "process time of all welds (settings.process.weld_time_s, or the weld's own process_time_s) [s]"),
    ("fixed_time_s", "float", "fixed time of the cycle, e.g. part transfer (settings.process.fixed_time_s) [s]"),
    ("cycle_time_s", "float", "cycle_travel_time_s + approach_depart_time_s + process_time_s + fixed_time_s [s]"),
    ("takt_s", "float", "takt time of the station (settings.process.takt_s; empty: none given) [s]"),
    ("takt_margin_s", "float", "takt_s - cycle_time_s; negative: the station misses its takt [s]"),
    ("travel_share_pct", "float", "cycle_travel_time_s / cycle_time_s [%]"),
    ("approach_depart_share_pct", "float", "approach_depart_time_s / cycle_time_s [%]"),
    ("process_share_pct", "float", "process_time_s / cycle_time_s [%]"),
    ("fixed_share_pct", "float", "fixed_time_s / cycle_time_s [%]"),
    ("energy_nm2s", "float", "integral of u^T u dt, summed over the segments [N^2 m^2 s]"),
    ("electrical_energy_j", "float", "electrical energy estimate, summed over the segments [J]"),
    ("copper_loss_j", "float", "of which copper losses [J]"),
    ("travel_time_change_pct", "float",
     "optimised against velocity tuned at the same c_e, over the segments both have [%] (empty on velocity-tuned rows)"),
    ("energy_change_pct", "float", "the same for energy_nm2s [%]"),
    ("electrical_energy_change_pct", "float", "the same for electrical_energy_j [%]"),
    ("objective", "str",
     "what was minimised: paper (c_e is the weight of u^T u [1/(N^2 m^2)]) or electrical (c_e holds c_el, the weight of the electrical energy [s/J])"),
    ("electrical_energy_kj", "float", "electrical energy of the cycle [kJ]"),
    ("energy_mwh_per_year", "float", "electrical energy per year at settings.plant.cycles_per_year cycles [MWh/year]"),
    ("energy_cost_per_year", "float", "its cost at settings.plant.price_per_kwh [currency/year]"),
    ("currency", "str", "currency of energy_cost_per_year (settings.plant.currency)"),
    ("co2_t_per_year", "float", "its CO2 at settings.plant.co2_kg_per_kwh [t/year]"),
    ("wrist_travel_rad", "float", "wrist_travel_rad summed over the segments [rad]"),
    ("wrist_reversals", "float", "wrist_reversals summed over the segments [-]"),
    ("wrist_travel_change_pct", "float", "optimised against velocity tuned, over the segments both have [%]"),
    ("wrist_reversal_ratio", "float",
     "optimised wrist reversals / velocity-tuned ones, over the segments both have [-]"),
)
PARETO = _table(
    "report/pareto.parquet",
    ("method", "str", "velocity_tuned or optimized"),
    ("c_e", "float", "energy weight [1/(N^2 m^2)]"),
    ("cycle_travel_time_s", "float", "travel time of the cycle [s]"),
    ("energy_nm2s", "float", "integral of u^T u dt over the cycle [N^2 m^2 s]"),
    ("electrical_energy_j", "float", "electrical energy estimate of the cycle [J]"),
    ("complete", "bool", "every segment has a trajectory"),
    ("pareto_optimal", "bool",
     "no other complete point of the same method is at least as fast and as low in the objective's energy (energy_nm2s for objective paper, electrical_energy_j for electrical)"),
    ("objective", "str", "paper or electrical (what c_e weighs)"),
)
SUMMARY = _table(
    "results/summary.parquet",
    ("station", "str", "station name"),
    ("scenario", "str", "scenario name (config scenarios)"),
    ("c_e", "float", "energy weight [1/(N^2 m^2)]"),
    ("segments", "int", "segments in the cycle [-]"),
    ("complete", "bool", "both methods have a trajectory for every segment"),
    ("failed", "int", "segments without a trajectory, both methods together [-]"),
    ("fallbacks", "int", "optimised segments that fell back to the velocity-tuned motion [-]"),
    ("velocity_tuned_cycle_travel_time_s", "float", "cycle travel time, velocity tuned [s]"),
    ("optimized_cycle_travel_time_s", "float", "cycle travel time, optimised [s]"),
    ("travel_time_change_pct", "float", "optimised against velocity tuned, over the segments both have [%]"),
    ("velocity_tuned_cycle_time_s", "float",
     "cycle time (travel + approach/depart + process + fixed), velocity tuned [s]"),
    ("optimized_cycle_time_s", "float", "the same, optimised [s]"),
    ("takt_s", "float", "takt time of the station (empty: none given) [s]"),
    ("velocity_tuned_takt_margin_s", "float", "takt_s - velocity_tuned_cycle_time_s; negative: misses the takt [s]"),
    ("optimized_takt_margin_s", "float", "takt_s - optimized_cycle_time_s [s]"),
    ("velocity_tuned_energy_nm2s", "float", "integral of u^T u dt over the cycle, velocity tuned [N^2 m^2 s]"),
    ("optimized_energy_nm2s", "float", "the same, optimised [N^2 m^2 s]"),
    ("energy_change_pct", "float", "optimised against velocity tuned [%]"),
    ("velocity_tuned_electrical_energy_j", "float", "electrical energy estimate of the cycle, velocity tuned [J]"),
    ("optimized_electrical_energy_j", "float", "the same, optimised [J]"),
    ("electrical_energy_change_pct", "float", "optimised against velocity tuned [%]"),
    ("objective", "str", "paper or electrical (what c_e weighs)"),
    ("velocity_tuned_electrical_energy_kj", "float", "electrical energy per cycle, velocity tuned [kJ]"),
    ("optimized_electrical_energy_kj", "float", "the same, optimised [kJ]"),
    ("velocity_tuned_energy_mwh_per_year", "float", "electrical energy per year, velocity tuned [MWh/year]"),
    ("optimized_energy_mwh_per_year", "float", "the same, optimised [MWh/year]"),
    ("saving_mwh_per_year", "float", "velocity tuned minus optimised [MWh/year]"),
    ("saving_cost_per_year", "float", "its cost [currency/year]"),
    ("currency", "str", "currency of saving_cost_per_year"),
    ("saving_co2_t_per_year", "float", "its CO2 [t/year]"),
    ("wrist_travel_change_pct", "float", "wrist joints 4-6: optimised travel against velocity tuned [%]"),
    ("wrist_reversal_ratio", "float", "wrist joints 4-6: optimised direction reversals / velocity-tuned ones [-]"),
)
LINE = _table(
    "results/lines/<line>/line.parquet",
    ("line", "str", "line name"),
    ("position", "int", "place of the station in the flow (0: first)"),
    ("station", "str", "station name"),
    ("scenario", "str", "config scenario the station ran in"),
    ("c_e", "float", "energy weight of the station's objective (c_e or c_el)"),
    ("objective", "str", "paper or electrical (what c_e weighs)"),
    ("method", "str", "velocity_tuned or optimized"),
    ("complete", "bool", "every segment and approach/depart move of the station has a trajectory"),
    ("cycle_travel_time_s", "float", "travel between the welds [s]"),
    ("approach_depart_time_s", "float", "approach and depart moves at the welds [s]"),
    ("process_time_s", "float", "process time of the station's welds [s]"),
    ("fixed_time_s", "float", "fixed time of the station's cycle [s]"),
    ("cycle_time_s", "float", "the four above summed [s]"),
    ("takt_s", "float", "takt time of the line [s]"),
    ("takt_margin_s", "float", "takt_s - cycle_time_s; negative: the station misses the line's takt [s]"),
    ("meets_takt", "bool", "cycle_time_s <= takt_s"),
    ("bottleneck", "bool", "the station with the longest cycle time of the line at this weight and method"),
    ("electrical_energy_kj", "float", "electrical energy of the station's cycle [kJ]"),
    ("energy_mwh_per_year", "float", "the same per year at the line's cycles_per_year [MWh/year]"),
)
SAMPLES = _table(
    "export/ce<c_e>_samples.parquet",
    ("t_s", "float", "time from the start of the cycle [s], every 4 ms"),
    ("segment", "int", "segment the sample belongs to"),
    ("method", "str", "optimized or velocity_tuned (fallback)"),
    ("q*_rad", "float", "joint positions [rad]"),
    ("qd*_rad_s", "float", "joint velocities [rad/s]"),
    ("qdd*_rad_s2", "float", "joint accelerations [rad/s^2]"),
    ("u*_nm", "float", "joint torques [Nm] (RNEA, tool included)"),
    ("tcp_x_m", "float", "TCP position in the station frame, x [m]"),
    ("tcp_y_m", "float", "y [m]"),
    ("tcp_z_m", "float", "z [m]"),
    ("tcp_qx", "float", "TCP orientation quaternion, x"),
    ("tcp_qy", "float", "y"),
    ("tcp_qz", "float", "z"),
    ("tcp_qw", "float", "w"),
)

MOVES = _table(
    "approach_moves/moves.parquet",
    ("weld", "str", "weld name"),
    ("move", "str", "approach (approach point -> weld) or depart (weld -> depart point, the same point)"),
    ("status", "str", "ok (verified) or failed"),
    ("reason", "str", "why it failed (empty otherwise)"),
    ("distance_m", "float", "length of the straight TCP line along the weld normal [m]"),
    ("exempt_m", "float",
     "stretch at the weld, along the normal, where the tip is exempt against the touched bodies (d_c + 5 mm; 0: nothing touched) [m]"),
    ("touched", "str", "cell bodies the tip touches at the weld, and those behind them (comma separated)"),
    ("pieces", "int", "straight joint-space pieces of the path (the robot rests between pieces) [-]"),
    ("line_deviation_m", "float", "largest distance of the TCP from the straight line, samples <= 0.5 mm apart [m]"),
    ("line_rotation_rad", "float", "largest angle of the TCP orientation from the weld's along the line [rad]"),
    ("travel_time_s", "float", "duration of the move, time-optimal along its path (step ii at c_e = 0) [s]"),
    ("exempt_time_s", "float", "of which in the exempt stretch [s]"),
    ("min_clearance_m", "float",
     "smallest clearance of the whole robot and tool outside the exempt stretch (certified checks) [m]"),
    ("min_clearance_exempt_m", "float",
     "smallest clearance in the exempt stretch, every pair but tip x touched (certified checks) [m]"),
    ("peak_velocity_ratio", "float", "largest |qd| / qd_max (1 ms samples) [-]"),
    ("peak_torque_ratio", "float", "largest |u| / u_max (1 ms samples, RNEA) [-]"),
    ("solver_status", "str", "the cone programs' status (optimal, acceptable; not_solved where none ran)"),
)

# -- weld sequencing (sequence.order optimise: the jobs sweep_pair and order_welds) ----------------
PAIRS = _table(
    "sequence/pairs/<from>/<to>_pair.parquet, sequence/pairs.parquet",
    ("origin", "str", "where the move starts: home or a weld (its approach point)"),
    ("target", "str", "where it ends: a weld (its approach point) or home"),
    ("weight", "float", "the weight of the pair costs (sequence.weight: c_e or c_el)"),
    ("status", "str", "ok (planned and velocity-tuned, both verified) or failed"),
    ("reason", "str", "why it failed (empty otherwise)"),
    ("travel_time_s", "float", "duration of the velocity-tuned move [s]"),
    ("energy_nm2s", "float", "integral of u^T u dt of the move [N^2 m^2 s]"),
    ("cost_s", "float", "the move's cost in the order: the velocity-tuned objective J at the weight [s]"),
    ("length_rad", "float", "length of the planned path in joint space [rad]"),
    ("straight", "bool", "the straight line is the path"),
    ("planning_time_s", "float", "wall time of the planner and simplification [s]"),
    ("tuning_time_s", "float", "wall time of the velocity tuning's cone programs [s]"),
    ("job_time_s", "float", "wall time of the pair's planning, tuning and verification in its job (the cell loaded before) [s]"),
)
ORDERS = _table(
    "sequence/orders.parquet",
    ("order", "str", "given (the station file's) or optimised"),
    ("welds", "str", "the welds in visiting order (space separated)"),
    ("tour", "str", "closed (back home after the last weld) or open"),
    ("admissible", "bool", "the order keeps the precedence, first and last, and every move has a motion"),
    ("travel_time_s", "float", "travel between the welds, velocity-tuned pair motions summed [s]"),
    ("energy_nm2s", "float", "integral of u^T u dt of those motions [N^2 m^2 s]"),
    ("cost_s", "float", "the order's cost: the pairs' costs summed [s]"),
    ("saving_s", "float", "the given order's cost minus this one's [s]"),
    ("status", "str", "optimal (proved by the exact solve), best_found (routing search) or given"),
    ("solver", "str", "what found the order: ortools_gls or exact_dp (given: none)"),
    ("time_limited", "bool", "the routing search stopped at its wall-time cap (time_limit_s)"),
    ("solve_time_s", "float", "wall time of the ordering [s]"),
)

# -- a station with several robots (ecomotion.cell, ecomotion.coordination) ------------------------
CELL_SCHEDULE = _table(
    "cell/ce<c_e>/schedule.parquet",
    ("robot", "str", "the robot"),
    ("block", "int", "the robot's block: segment k's motion and the weld it ends at (-1: the hold after the last)"),
    ("segment", "str", "the segment of the block (seg00, ...; empty for the final hold)"),
    ("kind", "str", "wait, move, approach, weld, depart, or done (standing after its last block until the cell's cycle ends)"),
    ("label", "str", "the move (from -> to) or the weld"),
    ("start_s", "float", "start in the cell's cycle [s]"),
    ("end_s", "float", "end [s]"),
    ("duration_s", "float", "end - start [s]"),
)
CELL_WAITS = _table(
    "cell/ce<c_e>/waits.parquet",
    ("robot", "str", "the robot that waits"),
    ("block", "int", "the block it waits before"),
    ("segment", "str", "the segment it waits before (at its start: home or a weld's approach point)"),
    ("at", "str", "where it stands while waiting"),
    ("wait_s", "float", "the wait [s]"),
    ("needed", "bool", "removing this wait alone (its later blocks start that much earlier) breaks a certified meeting"),
    ("meets", "str", "what would meet without it: the blocks (robot, segment, move) or standing robot, and the closest bodies"),
)
CELL_MEETINGS = _table(
    "cell/ce<c_e>/meetings.parquet",
    ("kind", "str", "blocks (two blocks moving), hold (a robot standing against a block) or holds (two standing)"),
    ("robot_a", "str", "first robot"),
    ("block_a", "int", "its block (kind hold, holds: the hold index: before block k, or after the last)"),
    ("robot_b", "str", "second robot"),
    ("block_b", "int", "its block (kind holds: its hold)"),
    ("forbidden_s", "str", "the forbidden start offsets s_b - s_a (blocks) or block times of b (hold) [s], rounded outward"),
    ("closest_m", "float", "smallest distance seen between the two (negative: penetration) [m]"),
    ("bodies", "str", "the two closest bodies"),
)
CELL = _table(
    "cell/cell.parquet",
    ("c_e", "float", "the weight of the robots' motions (their optimised motion at it, else the velocity-tuned)"),
    ("robot", "str", "a robot, or cell for the coordinated cell"),
    ("status", "str", "cell rows: ok (schedule found and certified), failed (why in reason); robot rows: ok or incomplete"),
    ("reason", "str", "why it failed (empty otherwise)"),
    ("blocks", "int", "blocks of the robot (segments), or of all robots"),
    ("busy_s", "float", "motion, approach/depart and process time of the robot (cell: of the slowest robot) [s]"),
    ("wait_s", "float", "the robot's waits (cell: all robots') [s]"),
    ("waits", "int", "waits longer than zero"),
    ("finish_s", "float", "when the robot is back (cell: the later robot's finish, the coordinated travel cycle) [s]"),
    ("cycle_time_s", "float", "cell rows: finish_s plus the station's fixed time (part transfer) [s]"),
    ("takt_s", "float", "the takt (NaN: none given) [s]"),
    ("takt_margin_s", "float", "takt - cycle time (negative: misses the takt) [s]"),
    ("uncoordinated_meet", "bool", "cell rows: started together without waits, the robots meet (the certificate fails)"),
    ("uncoordinated_meet_at_s", "float", "where that certificate first fails [s]"),
    ("min_clearance_m", "float", "smallest robot-robot distance at the certified checks of the coordinated cycle [m]"),
    ("certificate_checks", "int", "checks of that certificate (all pairs of robots)"),
    ("meetings", "int", "certified meetings found between blocks and holds"),
    ("schedule_status", "str", "optimal (both objectives proved by CP-SAT) or best_found (time limit)"),
    ("solver", "str", "the scheduling solver and its statuses"),
    ("solve_time_s", "float", "wall time of the scheduling [s]"),
    ("meetings_time_s", "float", "wall time of finding the meetings [s]"),
)

TABLES = (PLAN_STATS, TUNING_SUMMARY, OCP_SUMMARY, PATH, TRAJECTORY, SEGMENTS, STATION, PARETO, SUMMARY, LINE, SAMPLES,
          MOVES, PAIRS, ORDERS, CELL_SCHEDULE, CELL_WAITS, CELL_MEETINGS, CELL)
