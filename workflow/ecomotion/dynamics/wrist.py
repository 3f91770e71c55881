"""The wrist's motion: each joint's travel and its direction reversals with a dead band, and the wrist criteria.

A reversal counts only where the excursion between its two turning points exceeds
:data:`REVERSAL_EXCURSION_RAD` (0.25 deg, 4.4 mrad): the joint's position, at the nodes and at every
turning point inside an interval (the motion is quadratic in time there), passes a hysteresis filter
of that width, and the reversals are the turning points that survive it. A yield of a few mrad
out and back, or a hiccup in a monotone motion, is no reversal; a stop between two phases is none
either, and a change of direction across it is one once both excursions exceed the band.

The wrist criteria (issue 25), per wrist joint over a station's segments at one weight: the
optimised motion reverses at most twice as often as the velocity-tuned one and travels at most 10 %
further.
"""

from __future__ import annotations

import math

import numpy as np

#: a reversal counts only when the excursion between its two turning points exceeds this [rad] (0.25 deg)
REVERSAL_EXCURSION_RAD = math.radians(0.25)
#: the wrist criteria: optimised reversals at most this times the velocity-tuned ones, travel at most this
#: times the velocity-tuned travel, per wrist joint
MAX_REVERSAL_RATIO = 2.0
MAX_TRAVEL_RATIO = 1.10


def wrist_joints(n: int) -> list[int]:
    """Indices of the wrist joints 4-6 of a six-axis arm (the last three joints of a robot with at least 6)."""
    return list(range(n - 3, n)) if n >= 6 else []


def joint_travel(traj) -> np.ndarray:
    """Angle travelled per joint, integral of |qd| dt (n,), exact for the constant acceleration of every
    interval (a velocity that changes sign inside an interval is split at its zero)."""
    h = traj.interval_h[:, None]
    v0, v1 = traj.qd[:-1], traj.qd[1:]
    same = v0 * v1 >= 0
    with np.errstate(divide="ignore", invalid="ignore"):
        split = 0.5 * h * (v0**2 + v1**2) / (np.abs(v0) + np.abs(v1))
    return np.sum(np.where(same, 0.5 * h * np.abs(v0 + v1), np.nan_to_num(split)), axis=0)


def positions_with_turns(traj, j: int) -> np.ndarray:
    """Joint j's positions at the nodes and at every turning point inside an interval, in time order."""
    q, v, a, h = traj.q[:, j], traj.qd[:, j], traj.qdd[:, j], traj.interval_h
    out = [q[:1]]
    with np.errstate(divide="ignore", invalid="ignore"):
        tz = np.where(a != 0.0, -v[:-1] / a, np.nan)
    inside = (tz > 0) & (tz < h)
    for k in range(len(a)):
        if inside[k]:
            out.append([q[k] + v[k] * tz[k] + 0.5 * a[k] * tz[k] ** 2])
        out.append(q[k + 1:k + 2])
    return np.concatenate(out)


def hysteresis_reversals(x: np.ndarray, band: float = REVERSAL_EXCURSION_RAD) -> int:
    """Direction reversals of the sequence x with a dead band (a hysteresis filter of width ``band``): a
    direction is taken once x has spanned more than ``band`` (towards the extreme it reached last), and a
    reversal counts when x has come back more than ``band`` from the extreme of the current direction, so
    that the excursions on both sides of the turning point exceed the band."""
    x = np.asarray(x, float)
    return len(_turns(x, band)[1]) if len(x) >= 2 else 0


def _turns(x: np.ndarray, band: float) -> tuple[int, list[int]]:
    """The first direction (+1, -1; 0: x never spans more than ``band``) of the sequence x and the
    indices of its turning points that survive the hysteresis filter of :func:`hysteresis_reversals`
    (each the extreme of the excursion it ends)."""
    d = first = 0
    hi = lo = x[0]
    ext = 0
    turns: list[int] = []
    for k in range(1, len(x)):
        v = x[k]
        if d == 0:
            hi, lo = max(hi, v), min(lo, v)
            if hi - lo > band:
                d = first = 1 if v == hi else -1
                ext = k
        elif d * (v - x[ext]) > 0:
            ext = k
        elif d * (x[ext] - v) > band:
            turns.append(ext)
            d, ext = -d, k
    return first, turns


def node_directions(traj, joints, band: float = REVERSAL_EXCURSION_RAD) -> tuple[np.ndarray, np.ndarray]:
    """The direction each node of ``traj`` moves joint j in, for the joints ``joints``, and the joints that
    stand still: a bound for a motion that is to keep this motion's turns (step iii, issue 25).

    Returns ``signs`` (M+1, n) in {-1, 0, +1} and ``still`` (n,) bool. Between two of the motion's
    turning points (with the dead band, :func:`hysteresis_reversals`) the joint moves one way; a node
    whose velocity has that run's sign (or is zero) gets it, a node at a turning point or in a hiccup
    against the run (an excursion within the band) gets 0 (free). A joint whose whole motion spans
    less than the band is ``still``: its nodes get the direction of its net displacement where they
    move that way, 0 elsewhere. Another motion whose node velocities keep
    these signs (v_kj s_kj >= 0) turns joint j at most where this one does, plus inside the free
    stretches; with constant acceleration per interval it then travels exactly the sum of its runs'
    spans there."""
    n = traj.n_joints
    signs = np.zeros((len(traj.q), n), int)
    still = np.zeros(n, bool)
    for j in joints:
        x = positions_with_turns(traj, j)
        node = _node_samples(traj, j)
        first, turns = _turns(x, band)
        v = traj.qd[:, j]
        if first == 0:  # still: the net displacement's direction where the start moves that way
            still[j] = True
            d = np.sign(traj.q[-1, j] - traj.q[0, j])
            signs[:, j] = np.where(d * v >= 0, d, 0).astype(int)
            continue
        run = np.searchsorted(np.asarray(turns, int), np.arange(len(x)), side="right")  # turns at or before
        d = first * np.where(run % 2 == 0, 1, -1)
        at_turn = np.isin(np.arange(len(x)), turns)
        dn, tn = d[node], at_turn[node]
        signs[:, j] = np.where(~tn & (dn * v >= 0), dn, 0)
    return signs, still


def _node_samples(traj, j: int) -> np.ndarray:
    """Indices of the nodes in :func:`positions_with_turns`'s sequence of joint j (M+1,)."""
    v, a, h = traj.qd[:, j], traj.qdd[:, j], traj.interval_h
    with np.errstate(divide="ignore", invalid="ignore"):
        tz = np.where(a != 0.0, -v[:-1] / a, np.nan)
    inside = ((tz > 0) & (tz < h)).astype(int)
    return np.concatenate([[0], np.cumsum(1 + inside)])


def run_corridors(traj, joints, slack: float, band: float = REVERSAL_EXCURSION_RAD) -> tuple[np.ndarray, np.ndarray]:
    """Per node, the range of joint j's positions in the runs of ``traj`` it belongs to (between two turning
    points with the dead band; a node at a turning point belongs to both runs), widened by ``slack`` times
    each run's span on both sides: (lo, hi), each (M+1, n), -inf/+inf for the other joints and for a joint
    without a direction (:func:`node_directions`'s ``still``). Another motion within these bounds whose
    node velocities keep :func:`node_directions`' signs spans each run by at most (1 + 2 ``slack``) times
    as far, so it travels at most that much further (up to its turns inside an interval)."""
    m, n = len(traj.q), traj.n_joints
    lo, hi = np.full((m, n), -np.inf), np.full((m, n), np.inf)
    for j in joints:
        x = positions_with_turns(traj, j)
        node = _node_samples(traj, j)
        first, turns = _turns(x, band)
        if first == 0:
            continue
        bounds = [0, *turns, len(x) - 1]
        for a, b in zip(bounds[:-1], bounds[1:]):
            xr = x[a:b + 1]
            pad = slack * abs(x[b] - x[a])
            inside = (node >= a) & (node <= b)
            lo[inside, j] = np.maximum(lo[inside, j], xr.min() - pad)
            hi[inside, j] = np.minimum(hi[inside, j], xr.max() + pad)
    return lo, hi


def direction_reversals(traj, band: float = REVERSAL_EXCURSION_RAD) -> np.ndarray:
    """Direction reversals per joint (n,) with the dead band (module docstring)."""
    return np.array([hysteresis_reversals(positions_with_turns(traj, j), band) for j in range(traj.n_joints)], int)


def criteria(tuned_reversals, optimized_reversals, tuned_travel, optimized_travel) -> bool:
    """The wrist criteria on per-joint totals (arrays over the wrist joints): every joint reverses at most
    :data:`MAX_REVERSAL_RATIO` times as often and travels at most :data:`MAX_TRAVEL_RATIO` as far, give or take
    the dead band :data:`REVERSAL_EXCURSION_RAD` (a joint the tuned motion holds still may move within it: the
    tables count no motion there, and the wrist bounds of step (iii) keep such a joint in a 1 µrad box)."""
    tr, orv = np.asarray(tuned_reversals, float), np.asarray(optimized_reversals, float)
    tt, ot = np.asarray(tuned_travel, float), np.asarray(optimized_travel, float)
    if not (np.all(np.isfinite(tr)) and np.all(np.isfinite(orv)) and np.all(np.isfinite(tt)) and np.all(np.isfinite(ot))):
        return False
    return bool(np.all(orv <= MAX_REVERSAL_RATIO * tr) and np.all(ot <= MAX_TRAVEL_RATIO * tt + REVERSAL_EXCURSION_RAD))


#: the per-joint columns of the segment and station tables: the wrist's first, second and third joint
WRIST_NAMES = ("wrist1", "wrist2", "wrist3")


def segment_columns(traj) -> dict:
    """The wrist columns of one segment's row: together and per wrist joint, travel [rad] and reversals
    (NaN for a robot without a wrist or a failed segment)."""
    out = {"wrist_travel_rad": np.nan, "wrist_reversals": np.nan}
    out |= {f"{w}_{k}": np.nan for w in WRIST_NAMES for k in ("travel_rad", "reversals")}
    if traj is None or not wrist_joints(traj.n_joints):
        return out
    w = wrist_joints(traj.n_joints)
    travel, rev = joint_travel(traj)[w], direction_reversals(traj)[w]
    out |= {"wrist_travel_rad": float(travel.sum()), "wrist_reversals": float(rev.sum())}
    for name, t, r in zip(WRIST_NAMES, travel, rev):
        out |= {f"{name}_travel_rad": float(t), f"{name}_reversals": float(r)}
    return out


def station_columns(optimized, tuned) -> dict:
    """The wrist columns of a station's optimised row from the segments both methods have (frames with the
    :func:`segment_columns`): the change of travel, the ratio of reversals, and the criteria per joint
    ("met", "missed"; empty without a wrist)."""
    out = {"wrist_travel_change_pct": np.nan, "wrist_reversal_ratio": np.nan, "wrist_criteria": ""}
    if "wrist_travel_rad" not in optimized or not len(optimized):
        return out
    t_a, t_b = optimized["wrist_travel_rad"].sum(min_count=1), tuned["wrist_travel_rad"].sum(min_count=1)
    if np.isfinite(t_a) and np.isfinite(t_b) and t_b > 0:
        out["wrist_travel_change_pct"] = float(100.0 * (t_a / t_b - 1.0))
    r_b = tuned["wrist_reversals"].sum(min_count=1)
    if r_b > 0:
        out["wrist_reversal_ratio"] = float(optimized["wrist_reversals"].sum(min_count=1) / r_b)
    if not all(f"{w}_{k}" in optimized for w in WRIST_NAMES for k in ("reversals", "travel_rad")):
        return out
    sums = {m: [[df[f"{w}_{k}"].sum(min_count=1) for w in WRIST_NAMES] for k in ("reversals", "travel_rad")]
            for m, df in (("optimized", optimized), ("tuned", tuned))}
    if np.all(np.isfinite(sums["tuned"][1])):
        out["wrist_criteria"] = "met" if criteria(sums["tuned"][0], sums["optimized"][0], sums["tuned"][1],
                                                  sums["optimized"][1]) else "missed"
    return out
