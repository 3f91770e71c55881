"""The coordinated cell's motion, certified: every robot's whole cycle in time, all pairs clear by d_c.

:func:`timeline` puts a robot's blocks at their scheduled starts with the holds between (standing
still), as one :class:`~.motion.Motion` from 0 to the cell's cycle. :func:`certify_pair` scans the time
axis: at a time t both robots' configurations give the distance d; no point of robot A moves more
than B_A (its motion bound for the joint travels max|qd| dt) until t + dt, nor of B more than B_B, so
the step dt is the largest with B_A + B_B <= d - d_c. It fails where the slack runs out.
:func:`dense_pair` is the independent check: the distance of every pair of bodies at fixed steps,
without any bound.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..dynamics.motion import Motion, joined, standing
from ..export.timeline import Cycle
from .proximity import RobotPair
from .schedule import TICK_S, Schedule

MIN_STEP_S = 1e-7


def timeline(cycle: Cycle, starts, cycle_ticks: int) -> Motion:
    """The robot's motion over the whole cell cycle: holds (standing) and blocks at their start ticks."""
    parts, t = [], 0.0
    for b, s in zip(cycle.blocks, starts):
        s_t = s * TICK_S
        if s_t > t + 1e-12:
            parts.append(standing(b.motion.start, s_t - t))
        parts.append(b.motion)
        t = s_t + b.duration
    end = cycle_ticks * TICK_S
    parts.append(standing(cycle.blocks[-1].motion.end, max(end - t, 0.0) + 1e-9))
    return joined(parts)


@dataclass(frozen=True)
class PairCertificate:
    ok: bool
    min_clearance_m: float  # the smallest distance at the check points
    at_s: float  # where it was smallest
    pair: tuple[str, str]
    checks: int
    failed_at_s: tuple[float, ...]  # where the slack ran out (empty if ok)


def certify_pair(pair: RobotPair, ma: Motion, mb: Motion, d_c: float, min_slack: float = 1e-5,
                 max_failures: int = 20) -> PairCertificate:
    """Are robots A and B at least d_c apart at every instant of [0, min(durations)]?"""
    end = min(ma.duration, mb.duration)
    t, dt, checks = 0.0, 0.01, 0
    lowest, at, where, failed = np.inf, 0.0, ("", ""), []
    while True:
        qa, qb = ma.at(t), mb.at(t)
        d, names = pair.distance(qa, qb, d_c + 1.0)
        checks += 1
        if d < lowest:
            lowest, at, where = d, t, names
        slack = d - d_c
        if t >= end:
            if slack < min_slack:
                failed.append(t)
            break
        if slack < min_slack:
            failed.append(t)
            if len(failed) >= max_failures:
                break
            t = min(end, t + 1e-3)  # go on, to list the meetings
            continue
        dt = min(dt * 2.0, end - t)
        while True:
            Ba = pair.a.bound(qa, ma.speed(t, t + dt) * dt)
            Bb = pair.b.bound(qb, mb.speed(t, t + dt) * dt)
            if Ba + Bb <= slack or dt <= MIN_STEP_S:
                break
            dt *= 0.5
        if Ba + Bb > slack:
            failed.append(t)
            break
        t = min(end, t + dt)
    return PairCertificate(not failed, float(lowest), float(at), where, checks, tuple(failed))


def dense_pair(pair: RobotPair, ma: Motion, mb: Motion, step_s: float = 1e-3) -> tuple[float, float]:
    """(smallest distance, its time) over samples every ``step_s``, every pair of bodies queried."""
    end = min(ma.duration, mb.duration)
    times = np.append(np.arange(0.0, end, step_s), end)
    qa, _ = ma.sample(times)
    qb, _ = mb.sample(times)
    d = np.array([pair.dense(x, y) for x, y in zip(qa, qb)])
    k = int(np.argmin(d))
    return float(d[k]), float(times[k])


def schedule_timelines(cycles: dict[str, Cycle], schedule: Schedule) -> dict[str, Motion]:
    return {r: timeline(c, schedule.starts[r], schedule.cycle_ticks) for r, c in cycles.items()}
