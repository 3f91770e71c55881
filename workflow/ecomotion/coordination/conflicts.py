"""Where in time two robots come closer than d_c: certified sets of their blocks' relative timings.

For blocks A and B (fixed inner timing, each started at its own time) the pairs of block times
(tau_a, tau_b) are covered by cells that are either certified clear (the distance at the cell's centre
minus both robots' motion bounds over the cell is at least d_c) or, at the resolution, kept as
*blocked*; a blocked cell [a0, a1] x [b0, b1] forbids the start offsets s_B - s_A in [a0 - b1, a1 - b0].
A cell whose every point is closer than d_c (the centre's distance plus both bounds below d_c) is
blocked whole: its offsets are forbidden exactly. So the forbidden offsets contain every offset at
which the blocks meet, and no offset the cells have certified. A robot standing still (a hold) against
a block gives, the same way in one dimension, the block times at which the other robot reaches it.
"""

from __future__ import annotations

import bisect
import heapq
from dataclasses import dataclass

import numpy as np

from ..dynamics.motion import Motion
from .proximity import RobotPair

MIN_SLACK_M = 1e-5


@dataclass(frozen=True)
class Meeting:
    """Blocked relative timings of two blocks: ``intervals`` of offsets s_B - s_A [s] (block-block) or of
    block times of B (a hold of A against block B), merged; the closest pair seen and its distance."""

    intervals: tuple[tuple[float, float], ...]
    closest_m: float
    pair: tuple[str, str]
    queries: int


def _merge(iv: list[tuple[float, float]], gap: float = 0.0) -> tuple[tuple[float, float], ...]:
    out: list[list[float]] = []
    for lo, hi in sorted(iv):
        if out and lo <= out[-1][1] + gap:
            out[-1][1] = max(out[-1][1], hi)
        else:
            out.append([lo, hi])
    return tuple((float(a), float(b)) for a, b in out)


def _covered(iv: tuple[tuple[float, float], ...], lo: float, hi: float) -> bool:
    """Is [lo, hi] inside one of the merged, sorted intervals ``iv``?"""
    k = bisect.bisect_right(iv, (lo, np.inf)) - 1
    return k >= 0 and iv[k][0] <= lo and hi <= iv[k][1]


def block_meeting(pair: RobotPair, ma: Motion, mb: Motion, d_c: float, resolution_s: float) -> Meeting:
    """The start offsets s_B - s_A at which motion ``mb`` of robot B may come within d_c of ``ma`` of A.

    Only the offsets matter: a cell whose offsets are all forbidden already is not looked at (larger
    cells first, so that a cell blocked whole settles its offsets early)."""
    q0 = pair.queries
    heap = [(-(ma.duration * mb.duration), 0.0, ma.duration, 0.0, mb.duration)]
    forbidden: tuple[tuple[float, float], ...] = ()
    closest, where = np.inf, ("", "")
    while heap:
        _, a0, a1, b0, b1 = heapq.heappop(heap)
        if _covered(forbidden, a0 - b1, a1 - b0):
            continue
        qa, Va = ma.travel(a0, a1)
        qb, Vb = mb.travel(b0, b1)
        Ba, Bb = pair.a.bound(qa, Va), pair.b.bound(qb, Vb)
        need = d_c + Ba + Bb + MIN_SLACK_M
        d, names = pair.distance(qa, qb, need)
        if d < closest:
            closest, where = d, names
        if d >= need:
            continue
        wa, wb = a1 - a0, b1 - b0
        if d + Ba + Bb < d_c or (wa <= resolution_s and wb <= resolution_s):
            forbidden = _merge([*forbidden, (a0 - b1, a1 - b0)])
            continue
        if wa > resolution_s and (Ba >= Bb or wb <= resolution_s):
            m = 0.5 * (a0 + a1)
            halves = [(a0, m, b0, b1), (m, a1, b0, b1)]
        else:
            m = 0.5 * (b0 + b1)
            halves = [(a0, a1, b0, m), (a0, a1, m, b1)]
        for c in halves:
            heapq.heappush(heap, (-((c[1] - c[0]) * (c[3] - c[2])), *c))
    return Meeting(forbidden, float(closest), where, pair.queries - q0)


def hold_meeting(pair: RobotPair, qa: np.ndarray, mb: Motion, d_c: float, resolution_s: float) -> Meeting:
    """The times of motion ``mb`` (robot B) at which B may come within d_c of robot A standing at ``qa``."""
    q0 = pair.queries
    stack = [(0.0, mb.duration)]
    blocked, closest, where = [], np.inf, ("", "")
    while stack:
        b0, b1 = stack.pop()
        qb, Vb = mb.travel(b0, b1)
        Bb = pair.b.bound(qb, Vb)
        need = d_c + Bb + MIN_SLACK_M
        d, names = pair.distance(qa, qb, need)
        if d < closest:
            closest, where = d, names
        if d >= need:
            continue
        if d + Bb < d_c or b1 - b0 <= resolution_s:
            blocked.append((b0, b1))
            continue
        m = 0.5 * (b0 + b1)
        stack += [(b0, m), (m, b1)]
    return Meeting(_merge(blocked), float(closest), where, pair.queries - q0)


def swapped(pair: RobotPair) -> RobotPair:
    """The same two robots with their roles exchanged (B's hold against A's block)."""
    return RobotPair(pair.b, pair.a)
