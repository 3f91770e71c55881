"""Where a segment's time-energy front is too coarse: the time-constrained points to solve there.

The sweep gives each segment a few front points (:func:`ecomotion.report.takt.fronts_table`). Between two
neighbouring points (t_a, E_a) and (t_b, E_b), t_a < t_b, no motion is known: an allocation that could
use a travel time inside the gap must take t_a (and E_a) instead. For the multiple-choice knapsack of
:func:`~ecomotion.report.takt.allocate` on convex fronts the LP relaxation, which may take any point of
the lines between neighbours, puts every segment but at most one on a front point (Sinha and Zoltners,
1979); rounding that one to its faster neighbour meets the takt. So the allocation leaves at most one
gap of the takt unspent and pays at most that gap's energy step above the interpolated fronts: a gap of
g seconds costs at most g seconds of slack. The default threshold, :data:`GAP_S` = 0.1 s, keeps that
under a tenth of the line view's 1 s steps (``takt_minus_1s`` / ``takt_plus_1s``) and is about the
travel time a decade of the weight sweep moves a stud_welding segment (2.2 s over 22 segments from
c_e = 1e-9 to 1e-8, docs/takt.md).

:func:`refine_points` lists the gaps wider than the threshold, those next to the allocation's chosen
point at the station's takt first (the gaps the allocation would move into), then the widest, at most
``max_points`` of them; each becomes one time-constrained solve (:mod:`ecomotion.steps.time_bound`)
at the gap's midpoint, rounded down to the millisecond, started from the faster neighbour.

**The slow end** (``slow_end``). A station with slack at its takt may have every segment that the allocation
put on its slowest front point still able to spend time for energy, but the sweep knows no slower motion:
the slack stays unspent. With ``slow_end`` each such segment (its front has at least two points, so that it
has a slope) is solved once more beyond its slowest point: the least electrical energy within the slowest
point's travel time plus an equal share of the unspent slack (the takt minus the allocation's cycle, over
those segments), started from the slowest point and priced at 100 over its last gap's slope. The point's
``slower_*`` is that bound with the slowest point's energy (the front extended flat), so it counts as a
new point only where it uses less energy than the slowest one. These come before the gaps and do not count
against ``max_points``.
"""

from __future__ import annotations

import math

import pandas as pd

from .takt import Fixed, at_takt, front_points

#: a front gap in travel time above this is filled (see the module doc) [s]
GAP_S = 0.1
#: the time-constrained solve prices a joule at this many times the gap's own slope (steps.time_bound)
PRICE_FACTOR = 100.0


def bound_label(t_s: float) -> str:
    """A time bound as it appears in file names (whole milliseconds): 1.234."""
    return f"{t_s:.3f}"


def _gaps(fronts: pd.DataFrame) -> list[dict]:
    out = []
    for s, rows in zip(*front_points(fronts)[:2]):
        r = rows.sort_values("travel_time_s", kind="stable")
        for (ia, a), (ib, b) in zip(r.iterrows(), list(r.iterrows())[1:]):
            out.append({"segment": int(s), "gap_s": float(b["travel_time_s"] - a["travel_time_s"]),
                        "rows": (ia, ib), "faster": a, "slower": b})
    return out


def _point(kind: str, segment: int, bound: float, start, slope: float, slower_t: float, slower_e: float) -> dict:
    return {"segment": segment, "kind": kind, "time_bound_s": bound, "label": bound_label(bound),
            "gap_s": slower_t - float(start["travel_time_s"]), "start_method": str(start["method"]),
            "start_c_e": float(start["c_e"]), "faster_travel_time_s": float(start["travel_time_s"]),
            "faster_electrical_energy_j": float(start["electrical_energy_j"]),
            "slower_travel_time_s": slower_t, "slower_electrical_energy_j": slower_e,
            "price_s_per_j": PRICE_FACTOR / slope}


def _ms_down(t: float) -> float:
    return math.floor(1000.0 * t + 1e-6) / 1000.0  # the guard: 1.65 - 1e-16 is 1.650, not 1.649


def slow_end_points(fronts: pd.DataFrame, fixed: Fixed, takt_s: float, gap_s: float = GAP_S,
                    at: tuple | None = None) -> list[dict]:
    """The slow-end points of a station at its takt (see the module doc): none unless the allocation is
    optimal with more than ``gap_s`` unspent; ``at``: :func:`~ecomotion.report.takt.at_takt` of it, if known."""
    status, alloc, rows = at if at is not None else at_takt(fronts, fixed, takt_s)
    if status != "optimal" or alloc is None:
        return []
    slack = takt_s - (alloc.time_s + fixed.total_s)
    chosen = {int(r["segment"]): r.name for r in rows}
    capped = []
    for s, front in zip(*front_points(fronts)[:2]):
        r = front.sort_values("travel_time_s", kind="stable")
        if len(r) >= 2 and chosen.get(int(s)) == r.index[-1]:
            capped.append((int(s), r.iloc[-2], r.iloc[-1]))
    if not capped or slack <= gap_s:
        return []
    share = slack / len(capped)
    out = []
    for s, a, b in capped:
        tb = float(b["travel_time_s"])
        slope = (float(a["electrical_energy_j"]) - float(b["electrical_energy_j"])) / (tb - float(a["travel_time_s"]))
        bound = _ms_down(tb + share)
        if bound > tb and slope > 0:
            out.append(_point("slow_end", s, bound, b, slope, bound, float(b["electrical_energy_j"])))
    return out


def refine_points(fronts: pd.DataFrame, fixed: Fixed | None, takt_s: float | None, gap_s: float = GAP_S,
                  max_points: int = 0, slow_end: bool = False) -> list[dict]:
    """The time-constrained points to solve (see the module doc), in order of priority; each
    {segment, kind (gap or slow_end), time_bound_s, label, gap_s, start_method, start_c_e, faster_* and
    slower_* travel time and electrical energy, price_s_per_j}. ``fronts``: the sweep's (one level: no point
    is refined again)."""
    if max_points <= 0 and not slow_end:
        return []
    at = at_takt(fronts, fixed, takt_s) if takt_s is not None and fixed is not None and math.isfinite(takt_s) \
        else None
    out = slow_end_points(fronts, fixed, takt_s, gap_s, at) if slow_end and at is not None else []
    if max_points <= 0:
        return out
    chosen = {r.name for r in at[2]} if at is not None and at[0] in ("optimal", "best_found") else set()
    wide = [g for g in _gaps(fronts) if g["gap_s"] > gap_s]
    wide.sort(key=lambda g: (not (chosen & set(g["rows"])), -g["gap_s"], g["segment"]))
    taken = {(p["segment"], p["label"]) for p in out}
    for g in wide[:max_points]:
        a, b = g["faster"], g["slower"]
        ta, tb, ea, eb = (float(a["travel_time_s"]), float(b["travel_time_s"]), float(a["electrical_energy_j"]),
                          float(b["electrical_energy_j"]))
        bound = _ms_down(0.5 * (ta + tb))
        slope = (ea - eb) / (tb - ta)  # > 0 on a front: the slower point uses less energy
        p = _point("gap", g["segment"], bound, a, slope, tb, eb)
        if (p["segment"], p["label"]) not in taken:
            out.append(p)
    return out

