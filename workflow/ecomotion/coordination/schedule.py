"""The smallest waits that keep the robots of a cell apart: constraint programming over 1 ms ticks.

Variables: the start tick of every block of every robot; a robot's hold before block k lasts from the
end of block k - 1 (tick 0 for k = 0) to the start of block k, its last hold from its finish to the
cell's. Constraints, from the certified meetings (:mod:`.conflicts`), rounded outward by a tick:

* two blocks: their start offset avoids every forbidden interval (a domain constraint);
* a hold and a block: the hold is empty, or ends before the block reaches the standing robot, or
  starts after the block has passed it;
* two holds whose robots stand within d_c of each other: one is empty, or they do not overlap.

The objective is lexicographic: the cell's cycle (the last robot's finish), then the sum of the
robots' finishes (the total wait). CP-SAT solves both exactly (status ``optimal``) unless the time
limit stops it (``best_found``, said so). Waits are whole ticks; every block keeps its inner timing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .conflicts import block_meeting, hold_meeting, swapped
from ..export.timeline import Cycle
from .proximity import Placed, RobotPair

TICK_S = 1e-3


@dataclass(frozen=True)
class Constraint:
    """One certified meeting: kind "blocks" (block i of robot r and block j of robot s), "hold" (robot r
    standing in hold i, block j of robot s) or "holds" (hold i of r, hold j of s); ``ticks``: the
    forbidden offsets (blocks) or block times (hold), in ticks, rounded outward."""

    kind: str
    r: str
    i: int
    s: str
    j: int
    ticks: tuple[tuple[int, int], ...]
    closest_m: float
    pair: tuple[str, str]


@dataclass(frozen=True)
class Schedule:
    """Start tick of every block per robot, the cycle [ticks], the solver's status and the meetings."""

    starts: dict  # robot -> tuple of start ticks
    durations: dict  # robot -> tuple of block durations in ticks (rounded up)
    cycle_ticks: int
    status: str  # optimal | best_found | infeasible
    solver: str
    solve_time_s: float
    constraints: tuple[Constraint, ...]

    def holds(self, robot: str) -> list[tuple[int, int]]:
        """(start, end) tick of every hold of a robot: before each block, then after its last."""
        S, D = self.starts[robot], self.durations[robot]
        ends = [0] + [s + d for s, d in zip(S, D)]
        return [(ends[k], S[k]) for k in range(len(S))] + [(ends[-1], self.cycle_ticks)]

    def waits_s(self, robot: str) -> list[float]:
        """The wait before every block [s] (the last hold, after the cycle's work, is not a wait)."""
        return [(e - s) * TICK_S for s, e in self.holds(robot)[:-1]]

    def finish_ticks(self, robot: str) -> int:
        return self.starts[robot][-1] + self.durations[robot][-1]


def block_ticks(cycle: Cycle) -> tuple[int, ...]:
    """Every block's duration in whole ticks, rounded up (the robot stands at the block's end for the rest)."""
    return tuple(int(math.ceil(b.duration / TICK_S - 1e-9)) for b in cycle.blocks)


def back_to_back(cycles: dict[str, Cycle]) -> tuple[dict, int]:
    """The start ticks without any wait (every robot from 0, block after block) and the cycle's end tick."""
    starts, end = {}, 0
    for r, c in cycles.items():
        d = block_ticks(c)
        starts[r] = tuple(int(x) for x in np.cumsum([0, *d[:-1]]))
        end = max(end, starts[r][-1] + d[-1])
    return starts, end


def _ticks_out(lo: float, hi: float) -> tuple[int, int]:
    return math.floor(lo / TICK_S) - 1, math.ceil(hi / TICK_S) + 1


def meetings(cycles: dict[str, Cycle], placed: dict[str, Placed], d_c: float,
             resolution_s: float) -> list[Constraint]:
    """Every certified meeting between the robots' blocks and holds (pairs of robots in the given order)."""
    names = list(cycles)
    out: list[Constraint] = []
    for x, r in enumerate(names):
        for s in names[x + 1:]:
            pair = RobotPair(placed[r], placed[s])
            cr, cs = cycles[r], cycles[s]
            for i, bi in enumerate(cr.blocks):
                for j, bj in enumerate(cs.blocks):
                    m = block_meeting(pair, bi.motion, bj.motion, d_c, resolution_s)
                    if m.intervals:
                        out.append(Constraint("blocks", r, i, s, j, tuple(_ticks_out(*iv) for iv in m.intervals),
                                              m.closest_m, m.pair))
            for (u, cu, v, cv, p) in ((r, cr, s, cs, pair), (s, cs, r, cr, swapped(pair))):
                for i in range(len(cu.blocks) + 1):
                    qa = cu.hold_config(i)
                    for j, bj in enumerate(cv.blocks):
                        m = hold_meeting(p, qa, bj.motion, d_c, resolution_s)
                        if m.intervals:
                            out.append(Constraint("hold", u, i, v, j, tuple(_ticks_out(*iv) for iv in m.intervals),
                                                  m.closest_m, m.pair))
            for i in range(len(cr.blocks) + 1):
                for j in range(len(cs.blocks) + 1):
                    d, names_ = pair.distance(cr.hold_config(i), cs.hold_config(j), d_c + 1e-5)
                    if d < d_c + 1e-5:
                        out.append(Constraint("holds", r, i, s, j, (), d, names_))
    return out


def _hold_bounds(starts, durations, cycle, robot, k):
    S, D = starts[robot], durations[robot]
    lo = 0 if k == 0 else S[k - 1] + D[k - 1]
    hi = cycle if k == len(S) else S[k]
    return lo, hi


def violated(c: Constraint, starts: dict, durations: dict, cycle: int) -> bool:
    """Does the timing (start ticks, cycle) break the constraint?"""
    if c.kind == "blocks":
        off = starts[c.s][c.j] - starts[c.r][c.i]
        return any(lo <= off <= hi for lo, hi in c.ticks)
    if c.kind == "hold":
        hs, he = _hold_bounds(starts, durations, cycle, c.r, c.i)
        if he <= hs:
            return False
        sb = starts[c.s][c.j]
        return any(not (he <= sb + lo or hs >= sb + hi) for lo, hi in c.ticks)
    hs, he = _hold_bounds(starts, durations, cycle, c.r, c.i)
    ks, ke = _hold_bounds(starts, durations, cycle, c.s, c.j)
    return he > hs and ke > ks and not (he <= ks or ke <= hs)


def solve(cycles: dict[str, Cycle], constraints: list[Constraint], time_limit_s: float = 60.0) -> Schedule:
    """The smallest cycle, then the smallest total wait, over the constraints (CP-SAT, one worker)."""
    import time

    from ortools.sat.python import cp_model

    t_start = time.perf_counter()
    D = {r: block_ticks(c) for r, c in cycles.items()}
    H = 2 * sum(sum(d) for d in D.values()) + 10_000
    m = cp_model.CpModel()
    S = {r: [m.NewIntVar(0, H, f"s_{r}_{k}") for k in range(len(D[r]))] for r in cycles}
    C = m.NewIntVar(0, H, "cycle")
    for r in cycles:
        for k in range(1, len(D[r])):
            m.Add(S[r][k] >= S[r][k - 1] + D[r][k - 1])
        m.Add(C >= S[r][-1] + D[r][-1])

    def hold(robot, k):
        lo = 0 if k == 0 else S[robot][k - 1] + D[robot][k - 1]
        hi = C if k == len(D[robot]) else S[robot][k]
        return lo, hi

    for n, c in enumerate(constraints):
        if c.kind == "blocks":
            allowed, at = [], -2 * H
            for lo, hi in c.ticks:
                if lo - 1 >= at:
                    allowed.append([at, lo - 1])
                at = max(at, hi + 1)
            allowed.append([at, 2 * H])
            m.AddLinearExpressionInDomain(S[c.s][c.j] - S[c.r][c.i], cp_model.Domain.FromIntervals(allowed))
        elif c.kind == "hold":
            hs, he = hold(c.r, c.i)
            for lo, hi in c.ticks:
                empty, before, after = (m.NewBoolVar(f"c{n}_{x}_{lo}") for x in "eba")
                m.Add(he == hs).OnlyEnforceIf(empty)
                m.Add(he <= S[c.s][c.j] + lo).OnlyEnforceIf(before)
                m.Add(hs >= S[c.s][c.j] + hi).OnlyEnforceIf(after)
                m.AddBoolOr([empty, before, after])
        else:
            hs, he = hold(c.r, c.i)
            ks, ke = hold(c.s, c.j)
            opts = [m.NewBoolVar(f"c{n}_{x}") for x in range(4)]
            m.Add(he == hs).OnlyEnforceIf(opts[0])
            m.Add(ke == ks).OnlyEnforceIf(opts[1])
            m.Add(he <= ks).OnlyEnforceIf(opts[2])
            m.Add(ke <= hs).OnlyEnforceIf(opts[3])
            m.AddBoolOr(opts)
    solver = cp_model.CpSolver()
    solver.parameters.num_workers = 1
    solver.parameters.random_seed = 0
    statuses = []
    for phase in (0, 1):
        left = max(1.0, time_limit_s - (time.perf_counter() - t_start))
        solver.parameters.max_time_in_seconds = left
        if phase == 0:
            m.Minimize(C)
        else:
            m.Add(C == best_cycle)
            m.Minimize(sum(S[r][-1] + D[r][-1] for r in cycles))
        st = solver.Solve(m)
        statuses.append(st)
        if st not in (cp_model.OPTIMAL, cp_model.FEASIBLE):
            return Schedule({}, D, 0, "infeasible", f"CP-SAT {solver.StatusName(st)}",
                            time.perf_counter() - t_start, tuple(constraints))
        if phase == 0:
            best_cycle = int(solver.Value(C))
            hint = {v: solver.Value(v) for r in cycles for v in S[r]}
            for v, x in hint.items():
                m.AddHint(v, x)
    starts = {r: tuple(int(solver.Value(v)) for v in S[r]) for r in cycles}
    status = "optimal" if all(s == cp_model.OPTIMAL for s in statuses) else "best_found"
    names = "/".join(solver.StatusName(s) for s in statuses)
    return Schedule(starts, D, int(solver.Value(C)), status, f"CP-SAT ({names})", time.perf_counter() - t_start,
                    tuple(constraints))


def without_wait(schedule: Schedule, robot: str, k: int) -> dict:
    """The start ticks with robot's wait before block k removed (its later blocks start that much earlier)."""
    w = schedule.holds(robot)[k]
    gap = w[1] - w[0]
    starts = {r: list(v) for r, v in schedule.starts.items()}
    starts[robot] = [s - gap if n >= k else s for n, s in enumerate(starts[robot])]
    return starts


def why_waits(schedule: Schedule) -> list[dict]:
    """Every positive wait: robot, block, wait [s] and the meetings that removing it alone would cause."""
    out = []
    for r in schedule.starts:
        for k, w in enumerate(schedule.waits_s(r)):
            if w <= 0:
                continue
            starts = without_wait(schedule, r, k)
            cycle = max(starts[x][-1] + schedule.durations[x][-1] for x in starts)
            cycle = max(cycle, schedule.cycle_ticks)
            met = [c for c in schedule.constraints if violated(c, starts, schedule.durations, cycle)]
            out.append({"robot": r, "block": k, "wait_s": w, "meetings": met})
    return out
