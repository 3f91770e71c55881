"""The columns of the takt tables: every segment's time-energy front and the allocation at takt.

Kept beside :mod:`ecomotion.results.columns` (which lists them in its ``TABLES``) so that neither
module grows past its size (issue 30; the library: :mod:`ecomotion.report.takt`).
"""

from __future__ import annotations

from .table import table as _table

TAKT_FRONTS = _table(
    "report/takt_fronts.parquet",
    ("segment", "int", "segment index in the cycle"),
    ("start", "str", "name of the start point"),
    ("end", "str", "name of the end point"),
    ("c_e", "float", "the energy weight the motion was computed at"),
    ("method", "str", "velocity_tuned or optimized"),
    ("status", "str", "the motion's status in the segments table"),
    ("valid", "bool", "the motion passed every check with its method's own result"),
    ("travel_time_s", "float", "duration of the motion [s]"),
    ("electrical_energy_j", "float", "electrical energy of the drive model [J]"),
    ("candidate", "bool", "valid, with a travel time and an electrical energy: the allocation may choose it"),
    ("on_front", "bool",
     "a candidate that no other candidate of the segment is at least as fast (whole microseconds, rounded up) and as low in electrical energy"),
    ("chosen", "bool", "the allocation at the station's takt chose it"),
)
TAKT = _table(
    "report/takt.parquet",
    ("plan", "str",
     "allocation (one front point per segment, least energy at the takt), single_weight (the optimised cycle at the best single weight that meets the takt) or velocity_tuned (the velocity-tuned cycle at its best single weight)"),
    ("segment", "int", "segment index (-1: the cycle row of the plan)"),
    ("start", "str", "the segment's start (cycle on cycle rows)"),
    ("end", "str", "the segment's end (empty on cycle rows)"),
    ("c_e", "float", "the weight of the chosen motion (cycle rows: the plan's single weight; empty for the allocation)"),
    ("method", "str", "velocity_tuned or optimized (cycle rows: the plan's, mixed if both)"),
    ("status", "str",
     "segment rows: the motion's status; cycle rows: optimal (the allocation proved by CP-SAT), best_found (its time limit), met (a single weight meets the takt), infeasible (the takt cannot be met: the plan's fastest cycle), incomplete (a segment or approach/depart move without a verified motion), no_takt"),
    ("travel_time_s", "float", "duration of the chosen motion (cycle rows: the travel between the welds) [s]"),
    ("electrical_energy_j", "float", "electrical energy of the chosen motion (cycle rows: summed over the segments) [J]"),
    ("approach_depart_time_s", "float", "cycle rows: approach and depart moves (time-optimal, every plan) [s]"),
    ("process_time_s", "float", "cycle rows: process time of the welds [s]"),
    ("fixed_time_s", "float", "cycle rows: fixed time of the cycle [s]"),
    ("cycle_time_s", "float", "cycle rows: travel + approach/depart + process + fixed [s]"),
    ("takt_s", "float", "cycle rows: the takt the plan is held to [s]"),
    ("takt_margin_s", "float", "cycle rows: takt_s - cycle_time_s [s]"),
    ("meets_takt", "bool", "cycle rows: the plan meets the takt (travel times in whole microseconds rounded up)"),
    ("saving_vs_single_weight_pct", "float",
     "cycle rows: electrical energy saved against the single_weight plan, both meeting the takt [%]"),
    ("saving_vs_velocity_tuned_pct", "float", "cycle rows: the same against the velocity_tuned plan [%]"),
    ("takt_source", "str", "where the takt comes from: settings.process.takt_s or config takt_targets"),
    ("solve_time_s", "float", "cycle row of the allocation: wall time of the knapsack solve [s]"),
)
CELL_TAKT = _table(
    "cell/takt/takt.parquet",
    ("plan", "str",
     "allocation (every robot's front points, coordinated and certified, ecomotion.steps.takt_cell) or single_weight (the coordinated cell at the best single weight that meets the takt)"),
    ("robot", "str", "the robot (cell: the whole cell)"),
    ("segment", "int", "segment index of the robot (-1: the robot's or the cell's row)"),
    ("start", "str", "the segment's start (robot rows: robot; cell rows: cell)"),
    ("end", "str", "the segment's end (empty on robot and cell rows)"),
    ("c_e", "float", "the weight of the chosen motion (single_weight rows: the weight; empty on the allocation's totals)"),
    ("method", "str", "velocity_tuned or optimized (totals: mixed or empty)"),
    ("status", "str",
     "segment rows: the motion's status; cell rows: met (coordinated, certified, within the takt), not_met (the budgets tightened for the waits did not get there), infeasible (a robot alone cannot meet the takt), failed (the coordination failed: reason), incomplete, no_takt"),
    ("reason", "str", "why not met (empty otherwise)"),
    ("travel_time_s", "float", "duration of the chosen motion (robot rows: its travel summed) [s]"),
    ("electrical_energy_j", "float", "electrical energy of the chosen motion (robot rows: summed; cell rows: all robots) [J]"),
    ("wait_s", "float", "robot and cell rows: the waits of the coordinated schedule [s]"),
    ("finish_s", "float", "robot rows: when the robot is back; cell rows: the later robot's finish [s]"),
    ("cycle_time_s", "float", "cell rows: finish_s plus the fixed time [s]"),
    ("takt_s", "float", "cell rows: the takt [s]"),
    ("takt_margin_s", "float", "cell rows: takt_s - cycle_time_s [s]"),
    ("meets_takt", "bool", "cell rows: the certified coordinated cycle meets the takt"),
    ("rounds", "int", "cell row of the allocation: coordinations run (each with the budgets tightened by the last one's excess)"),
    ("saving_vs_single_weight_pct", "float", "cell row of the allocation: electrical energy saved against the single_weight plan [%]"),
)
