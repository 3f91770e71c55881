"""A cell's robots coordinated at one weight: their cycles, the meetings, the waits, the certificate.

:func:`robot_cycle` makes a robot's blocks from its segments' motions (the optimised one where valid,
else the velocity-tuned, as the export takes them), its approach and depart moves and process times.
:func:`coordinate` finds the certified meetings, solves the waits, certifies the coordinated cycle of
every pair of robots and the cycle without waits (does it need coordination at all?), and returns the
rows of the cell tables (:data:`~ecomotion.results.columns.CELL_SCHEDULE`, ``CELL_WAITS``, ``CELL_MEETINGS``,
``CELL``). A robot with a missing motion makes the cell failed (named), never a schedule of part of it.
"""

from __future__ import annotations

import itertools
import logging
import math
import time
from dataclasses import dataclass, field


from ..coordination import certify, schedule
from ..coordination.proximity import Placed, RobotPair
from ..results.columns import CELL, CELL_MEETINGS, CELL_SCHEDULE, CELL_WAITS
from ..export import timeline

log = logging.getLogger("ecomotion")


@dataclass(frozen=True)
class RobotInput:
    """What the coordination takes of one robot: its station, robot, motions and weld moves."""

    name: str
    station: object  # ecomotion.station.station.Station (built from its part of the prepared record)
    robot: object  # ecomotion.robot.robot.Robot
    parts: list  # (segment index, method, trajectory or None) per segment (ecomotion.export.cycle.cycle_parts)
    moves: dict = field(default_factory=dict)  # (weld, "approach" | "depart") -> trajectory


@dataclass(frozen=True)
class CellResult:
    rows: dict  # table name -> rows
    cycles: dict  # robot -> timeline.Cycle (empty when incomplete)
    schedule: schedule.Schedule | None
    timelines: dict  # robot -> motion.Motion over the cell's cycle (empty unless certified)
    ok: bool


def robot_cycle(ri: RobotInput) -> tuple[timeline.Cycle | None, str]:
    """The robot's blocks, or None and why not (a segment without a motion, a failed weld move)."""
    return timeline.station_cycle(ri.name, ri.station, ri.parts, ri.moves)


def _where(cycle: timeline.Cycle, k: int) -> str:
    """Where a robot stands in hold k (before block k; after the last)."""
    if k >= len(cycle.blocks):
        return cycle.blocks[-1].name.split(" -> ")[-1] + " (cycle done)"
    start = cycle.blocks[k].name.split(" -> ")[0]
    return "home" if start == "home" else f"{start} (approach point)"


def describe(c: schedule.Constraint, cycles: dict) -> str:
    """One meeting in words."""
    def blk(r, i):
        b = cycles[r].blocks[i]
        return f"{r} {b.segment} ({b.name})"

    if c.kind == "blocks":
        what = f"{blk(c.r, c.i)} with {blk(c.s, c.j)}"
    elif c.kind == "hold":
        what = f"{c.r} standing at {_where(cycles[c.r], c.i)} with {blk(c.s, c.j)}"
    else:
        what = f"{c.r} standing at {_where(cycles[c.r], c.i)} with {c.s} standing at {_where(cycles[c.s], c.j)}"
    return f"{what}: {c.pair[0]} and {c.pair[1]} at {c.closest_m * 1000:.0f} mm"


def _forbidden_text(c: schedule.Constraint) -> str:
    return " ".join(f"[{lo * schedule.TICK_S:.3f}, {hi * schedule.TICK_S:.3f}]" for lo, hi in c.ticks)


def _schedule_rows(cycles: dict, sc: schedule.Schedule) -> list[dict]:
    rows = []
    for r, cyc in cycles.items():
        holds = sc.holds(r)
        for k, b in enumerate(cyc.blocks):
            hs, he = holds[k]
            if he > hs:
                rows.append(CELL_SCHEDULE.row(robot=r, block=k, segment=b.segment, kind="wait", label=_where(cyc, k),
                                              start_s=hs * schedule.TICK_S, end_s=he * schedule.TICK_S,
                                              duration_s=(he - hs) * schedule.TICK_S))
            s0 = sc.starts[r][k] * schedule.TICK_S
            last = len(b.pieces) - 1
            for n, (kind, label, a, e) in enumerate(b.pieces):
                if n == last:  # the block holds its tick: the robot stands at its end for the rest of the tick
                    e = sc.durations[r][k] * schedule.TICK_S
                rows.append(CELL_SCHEDULE.row(robot=r, block=k, segment=b.segment, kind=kind, label=label,
                                              start_s=s0 + a, end_s=s0 + e, duration_s=e - a))
        hs, he = holds[-1]
        rows.append(CELL_SCHEDULE.row(robot=r, block=-1, segment="", kind="done", label=_where(cyc, len(cyc.blocks)),
                                      start_s=hs * schedule.TICK_S, end_s=he * schedule.TICK_S,
                                      duration_s=(he - hs) * schedule.TICK_S))
    return rows


def _certify_all(placed: dict, timelines: dict, d_c: float) -> tuple[bool, float, int, float, str]:
    """Every pair of robots over the whole cycle: (ok, smallest distance, checks, first failure [s], pair)."""
    ok, lowest, checks, first, what = True, math.inf, 0, math.nan, ""
    for r, s in itertools.combinations(list(timelines), 2):
        c = certify.certify_pair(RobotPair(placed[r], placed[s]), timelines[r], timelines[s], d_c)
        checks += c.checks
        lowest = min(lowest, c.min_clearance_m)
        if not c.ok:
            ok = False
            if not (first <= c.failed_at_s[0]):
                first, what = c.failed_at_s[0], f"{c.pair[0]} and {c.pair[1]}"
    return ok, lowest, checks, first, what


def coordinate(robots: list[RobotInput], d_c: float, c_e: float, resolution_s: float = 0.01,
               time_limit_s: float = 60.0, fixed_time_s: float = 0.0, takt_s: float | None = None) -> CellResult:
    """Coordinate the robots' cycles at one weight (see the module doc)."""
    takt = math.nan if takt_s is None else float(takt_s)
    cycles, reasons = {}, []
    for ri in robots:
        cyc, why = robot_cycle(ri)
        if cyc is None:
            reasons.append(why)
        else:
            cycles[ri.name] = cyc
    robot_rows = [CELL.row(c_e=c_e, robot=ri.name, status="ok" if ri.name in cycles else "incomplete",
                           reason="" if ri.name in cycles else next(w for w in reasons if w.startswith(ri.name + ":")),
                           blocks=len(cycles[ri.name].blocks) if ri.name in cycles else 0,
                           busy_s=cycles[ri.name].busy_s if ri.name in cycles else math.nan, takt_s=takt)
                  for ri in robots]
    if reasons:
        cell = CELL.row(c_e=c_e, robot="cell", status="failed", reason="; ".join(reasons), takt_s=takt)
        return CellResult({"cell": robot_rows + [cell], "schedule": [], "waits": [], "meetings": []}, {}, None, {},
                          False)
    placed = {ri.name: Placed(ri.robot, ri.name) for ri in robots}
    t0 = time.perf_counter()
    cons = schedule.meetings(cycles, placed, d_c, resolution_s)
    t_meet = time.perf_counter() - t0
    log.info("%d meetings found in %.1f s", len(cons), t_meet)
    # without waits: every robot starts at 0 and runs its blocks back to back
    free, free_end = schedule.back_to_back(cycles)
    free_tl = {r: certify.timeline(c, free[r], free_end) for r, c in cycles.items()}
    free_ok, _, _, free_at, free_pair = _certify_all(placed, free_tl, d_c)
    sc = schedule.solve(cycles, cons, time_limit_s)
    meeting_rows = [CELL_MEETINGS.row(kind=c.kind, robot_a=c.r, block_a=c.i, robot_b=c.s, block_b=c.j,
                                      forbidden_s=_forbidden_text(c), closest_m=c.closest_m,
                                      bodies=f"{c.pair[0]} and {c.pair[1]}") for c in cons]
    base = dict(c_e=c_e, robot="cell", blocks=sum(len(c.blocks) for c in cycles.values()),
                busy_s=max(c.busy_s for c in cycles.values()), takt_s=takt, uncoordinated_meet=not free_ok,
                uncoordinated_meet_at_s=free_at, meetings=len(cons), schedule_status=sc.status, solver=sc.solver,
                solve_time_s=sc.solve_time_s, meetings_time_s=t_meet)
    if sc.status == "infeasible":
        cell = CELL.row(status="failed", reason="no waits keep the robots apart (the scheduling is infeasible)", **base)
        return CellResult({"cell": robot_rows + [cell], "schedule": [], "waits": [], "meetings": meeting_rows},
                          cycles, sc, {}, False)
    timelines = certify.schedule_timelines(cycles, sc)
    ok, lowest, checks, fail_at, fail_pair = _certify_all(placed, timelines, d_c)
    why = {(w["robot"], w["block"]): w["meetings"] for w in schedule.why_waits(sc)}
    wait_rows = []
    for r, cyc in cycles.items():
        for k, w in enumerate(sc.waits_s(r)):
            if w > 0:
                met = why.get((r, k), [])
                wait_rows.append(CELL_WAITS.row(robot=r, block=k, segment=cyc.blocks[k].segment, at=_where(cyc, k),
                                                wait_s=w, needed=bool(met),
                                                meets="; ".join(describe(c, cycles) for c in met)))
    for row in robot_rows:
        r = row["robot"]
        ws = sc.waits_s(r)
        row.update(wait_s=float(sum(ws)), waits=int(sum(w > 0 for w in ws)),
                   finish_s=sc.finish_ticks(r) * schedule.TICK_S)
    finish = sc.cycle_ticks * schedule.TICK_S
    cycle = finish + float(fixed_time_s)
    cell = CELL.row(status="ok" if ok else "failed",
                    reason="" if ok else f"the coordinated cycle's certificate fails at {fail_at:.3f} s ({fail_pair})",
                    wait_s=float(sum(sum(sc.waits_s(r)) for r in cycles)), waits=len(wait_rows), finish_s=finish,
                    cycle_time_s=cycle, takt_margin_s=takt - cycle, min_clearance_m=lowest,
                    certificate_checks=checks, **base)
    return CellResult({"cell": robot_rows + [cell], "schedule": _schedule_rows(cycles, sc), "waits": wait_rows,
                       "meetings": meeting_rows}, cycles, sc, timelines if ok else {}, ok)
