"""A cell's robots at takt: each robot's allocation, coordinated and certified, until the cell meets it.

The cell's cycle is the later robot's finish (its motions, weld moves, process times and the waits of
the coordinated schedule, :func:`~ecomotion.steps.coordinate.coordinate`) plus the fixed time. The waits
depend on the motions chosen, so the allocation is not one knapsack: :func:`cell_at_takt` allocates each
robot exactly (:func:`ecomotion.report.takt.at_takt`) within the takt minus a reserve (none at first),
coordinates and certifies the chosen motions, and where a robot finishes after the takt adds its excess
to its reserve and repeats. What it returns is always a coordinated, certified cycle of verified
motions; that it meets the takt with the least energy is not proved (status ``met``, not ``optimal``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import pandas as pd

from ..report.takt import Fixed, at_takt, motion_key
from .coordinate import CellResult, RobotInput, coordinate


@dataclass(frozen=True)
class RobotFronts:
    """One robot of the cell: its station, robot, takt fronts (:data:`~ecomotion.results.columns.TAKT_FRONTS`),
    its approach/depart and process time [s], weld moves and every trajectory by
    :func:`~ecomotion.report.takt.motion_key` (method, segment, c_e or a time-bounded motion's bound)."""

    name: str
    station: object
    robot: object
    fronts: pd.DataFrame
    approach_depart_s: float
    process_s: float
    moves: dict = field(default_factory=dict)
    trajectories: dict = field(default_factory=dict)


@dataclass(frozen=True)
class CellTakt:
    status: str  # met, not_met (the last round still misses), infeasible (a robot alone cannot), failed, incomplete
    reason: str
    rounds: int
    chosen: dict  # robot -> the chosen front rows, in cycle order
    result: CellResult | None  # the last coordination
    reserve_s: dict  # robot -> the time held back from its budget in the last round [s]


def cell_at_takt(robots: list[RobotFronts], d_c: float, takt_s: float, fixed_time_s: float = 0.0,
                 resolution_s: float = 0.01, time_limit_s: float = 60.0, rounds: int = 6) -> CellTakt:
    """See the module doc; ``rounds``: how many coordinations at most."""
    reserve = {r.name: 0.0 for r in robots}
    chosen, res = {}, None
    for k in range(1, rounds + 1):
        for r in robots:
            fixed = Fixed(r.approach_depart_s, r.process_s, fixed_time_s + reserve[r.name], True)
            status, _, rows = at_takt(r.fronts, fixed, takt_s)
            if status == "incomplete":
                return CellTakt("incomplete", f"{r.name}: a segment without a verified motion", k, chosen, res, reserve)
            if status == "infeasible":
                why = (f"{r.name} alone cannot meet the takt" if k == 1 else
                       f"{r.name} cannot finish {reserve[r.name]:.3f} s earlier for the waits of the coordination")
                return CellTakt("infeasible" if k == 1 else "not_met", why, k, chosen, res, reserve)
            chosen[r.name] = rows
        inputs = [RobotInput(r.name, r.station, r.robot,
                             [(int(c["segment"]), str(c["method"]), r.trajectories[motion_key(c)])
                              for c in chosen[r.name]], r.moves) for r in robots]
        res = coordinate(inputs, d_c, math.nan, resolution_s, time_limit_s, fixed_time_s, takt_s)
        if not res.ok:
            cell = res.rows["cell"][-1]
            return CellTakt("failed", cell["reason"], k, chosen, res, reserve)
        cell = res.rows["cell"][-1]
        if cell["cycle_time_s"] <= takt_s:
            return CellTakt("met", "", k, chosen, res, reserve)
        for row in res.rows["cell"][:-1]:
            excess = row["finish_s"] + fixed_time_s - takt_s
            if excess > 0:
                reserve[row["robot"]] += excess + 1e-6
    return CellTakt("not_met", f"still {cell['cycle_time_s'] - takt_s:.3f} s over the takt after {rounds} rounds",
                    rounds, chosen, res, reserve)


def energy_j(ct: CellTakt) -> float:
    """The electrical energy of the chosen motions of all robots [J]."""
    return float(sum(float(c["electrical_energy_j"]) for rows in ct.chosen.values() for c in rows))


def best_single_weight(cells: list[pd.DataFrame], stations: dict, takt_s: float) -> dict:
    """The coordinated cell at the weight that meets the takt with the least electrical energy: ``cells`` the
    cell tables of coordinate_cell (one per weight), ``stations`` robot -> its station table (the optimised
    rows' energy is what the coordinated cycle plays). {status (met, infeasible, incomplete), c_e, cycle_time_s,
    wait_s, finish_s, electrical_energy_j}; infeasible: the fastest certified weight."""
    options = []
    for t in cells:
        cell = t[t["robot"] == "cell"]
        if not len(cell) or cell["status"].iloc[0] != "ok":
            continue
        c = cell.iloc[0]
        rows = [s[(s["c_e"] == c["c_e"]) & (s["method"] == "optimized")] for s in stations.values()]
        if any(not len(r) or not bool(r["complete"].iloc[0]) for r in rows):
            continue
        options.append({"c_e": float(c["c_e"]), "cycle_time_s": float(c["cycle_time_s"]), "wait_s": float(c["wait_s"]),
                        "finish_s": float(c["finish_s"]),
                        "electrical_energy_j": float(sum(float(r["electrical_energy_j"].iloc[0]) for r in rows))})
    if not options:
        return {"status": "incomplete"}
    ok = [o for o in options if o["cycle_time_s"] <= takt_s]
    if ok:
        return {"status": "met", **min(ok, key=lambda o: (o["electrical_energy_j"], o["c_e"]))}
    return {"status": "infeasible", **min(options, key=lambda o: o["cycle_time_s"])}


def takt_rows(ct: CellTakt, single: dict, takt_s: float) -> list[dict]:
    """The rows of :data:`~ecomotion.results.columns.CELL_TAKT`: the allocation per robot and segment, per
    robot and for the cell, and the single weight's cell row."""
    from ..results.columns import CELL_TAKT

    rows = []
    robot_rows = {r["robot"]: r for r in ct.result.rows["cell"][:-1]} if ct.result is not None else {}
    cell = ct.result.rows["cell"][-1] if ct.result is not None else {}
    for robot, chosen in ct.chosen.items():
        for c in chosen:
            rows.append(CELL_TAKT.row(plan="allocation", robot=robot, segment=int(c["segment"]), start=c["start"],
                                      end=c["end"], c_e=float(c["c_e"]), time_bound_s=float(c["time_bound_s"]),
                                      method=c["method"], status=c["status"],
                                      travel_time_s=float(c["travel_time_s"]),
                                      electrical_energy_j=float(c["electrical_energy_j"])))
        rr = robot_rows.get(robot, {})
        rows.append(CELL_TAKT.row(plan="allocation", robot=robot, segment=-1, start="robot", c_e=math.nan,
                                  method="", travel_time_s=float(sum(float(c["travel_time_s"]) for c in chosen)),
                                  electrical_energy_j=float(sum(float(c["electrical_energy_j"]) for c in chosen)),
                                  wait_s=rr.get("wait_s", math.nan), finish_s=rr.get("finish_s", math.nan)))
    met = ct.status == "met"
    e = energy_j(ct) if ct.chosen else math.nan
    base = single.get("electrical_energy_j", math.nan) if single.get("status") == "met" else math.nan
    rows.append(CELL_TAKT.row(plan="allocation", robot="cell", segment=-1, start="cell", c_e=math.nan, method="",
                              status=ct.status, reason=ct.reason, electrical_energy_j=e,
                              wait_s=cell.get("wait_s", math.nan), finish_s=cell.get("finish_s", math.nan),
                              cycle_time_s=cell.get("cycle_time_s", math.nan), takt_s=takt_s,
                              takt_margin_s=takt_s - cell.get("cycle_time_s", math.nan), meets_takt=met,
                              rounds=ct.rounds, saving_vs_single_weight_pct=100.0 * (1.0 - e / base) if met else math.nan))
    rows.append(CELL_TAKT.row(plan="single_weight", robot="cell", segment=-1, start="cell",
                              c_e=single.get("c_e", math.nan), method="optimized", status=single["status"],
                              electrical_energy_j=single.get("electrical_energy_j", math.nan),
                              wait_s=single.get("wait_s", math.nan), finish_s=single.get("finish_s", math.nan),
                              cycle_time_s=single.get("cycle_time_s", math.nan), takt_s=takt_s,
                              takt_margin_s=takt_s - single.get("cycle_time_s", math.nan),
                              meets_takt=single["status"] == "met"))
    return rows


def format_cell_takt(title: str, rows: list[dict]) -> str:
    """The cell rows as text."""
    out = [f"{title}: the cell at takt (each robot's allocation, coordinated and certified)"]
    for r in rows:
        if r["robot"] == "cell":
            what = "allocation, coordinated" if r["plan"] == "allocation" else f"best single weight (c_e = {r['c_e']:g})"
            if not math.isfinite(r["cycle_time_s"]):
                out.append(f"  {what:<36} {r['status']}" + (f": {r['reason']}" if r["reason"] else ""))
                continue
            sv = (f", saves {r['saving_vs_single_weight_pct']:.1f}% against the single weight"
                  if math.isfinite(r["saving_vs_single_weight_pct"]) else "")
            out.append(f"  {what:<36} cycle {r['cycle_time_s']:.3f} s (waits {r['wait_s']:.3f} s) against the takt "
                       f"{r['takt_s']:.3f} s: {r['status']}, {r['electrical_energy_j'] / 1e3:.3f} kJ{sv}"
                       + (f" ({r['rounds']} rounds)" if r["plan"] == "allocation" else "")
                       + (f"; {r['reason']}" if r["reason"] else ""))
        elif r["segment"] == -1:
            out.append(f"  {r['robot']:<10} travel {r['travel_time_s']:.3f} s, waits {r['wait_s']:.3f} s, finishes at "
                       f"{r['finish_s']:.3f} s, {r['electrical_energy_j'] / 1e3:.3f} kJ")
    return "\n".join(out)
