"""What a tracked motion keeps: its joint and TCP deviation from the plan and its clearance, densely.

The deviations are read at the controller instants (1 ms): the largest joint error |q - q_r| over
the joints and the time [rad], the largest distance of the tracked TCP from the planned one at the
same instant (forward kinematics) [m]. The clearance is sampled so that no robot point moves more
than ``step_m`` (1 mm) between two samples: between consecutive controller instants the motion is
read as the straight joint-space line (over 1 ms the arm's path leaves that line by about
qdd T^2 / 8, a micrometre), cut into as many pieces as the motion bound of the collision model
(its sensitivity weights w(q) and the lever arms downstream, paper II-F) needs; every sample's
clearance is exact (coal through :class:`~ecomotion.geometry.collision.ClearanceTracker`, which
queries only the pairs that can be the closest). A distance is 1-Lipschitz in the position of each
body, so the true smallest clearance lies within ``step_m`` below the one reported.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..geometry.kinematics import tcp_positions

STEP_M = 1.0e-3  #: the largest motion of any robot point between two clearance samples [m]


@dataclass(frozen=True)
class Deviation:
    joint_rad: float  # largest |q - q_r| over joints and instants [rad]
    joint: int  # the joint where it is (0-based)
    tcp_m: float  # largest |p_tcp(q) - p_tcp(q_r)| [m]
    t_s: float  # when the TCP deviation is largest [s]


def deviation(robot, times: np.ndarray, q: np.ndarray, q_ref: np.ndarray) -> Deviation:
    """The largest joint and TCP deviation of a tracked motion from its reference."""
    err = np.abs(np.asarray(q) - np.asarray(q_ref))
    i = int(np.unravel_index(np.argmax(err), err.shape)[1]) if err.size else 0
    dist = np.linalg.norm(tcp_positions(robot, q) - tcp_positions(robot, q_ref), axis=1)
    k = int(np.argmax(dist))
    return Deviation(float(err.max(initial=0.0)), i, float(dist[k]), float(times[k]))


@dataclass(frozen=True)
class TrackedClearance:
    min_clearance_m: float  # smallest clearance over the samples [m]
    t_s: float  # when [s]
    pair: tuple[str, str]  # the closest bodies there
    samples: int


@dataclass(frozen=True)
class Profile:
    """A motion's clearance per controller interval, for bounding a nearby motion's: the smallest sampled
    clearance on each interval, the sensitivity weights at its start and its joint travel."""

    interval_min: np.ndarray  # (K,) [m]
    weights: np.ndarray  # (K, n) w(q_k) [m/rad]
    travel: np.ndarray  # (K, n) |q_{k+1} - q_k| [rad]


def _scan(cm, times, q, k: int, track, step_m: float, fresh: bool, best, w=None):
    """Sample interval k of the motion (without its start unless ``fresh``); returns the best (phi, t, pair),
    the interval's smallest sample, the samples and the weights at its start."""
    a, b = q[k], q[k + 1]
    d = b - a
    w = cm.weights(a) if w is None else w
    moved = cm.motion_bound(w, np.abs(d))
    m = max(1, int(np.ceil(moved / step_m)))
    low, count = np.inf, 0
    for i in range(0 if fresh else 1, m + 1):
        s = i / m
        c = track.clearance(a + s * d, None if (fresh and i == 0) else moved / m)
        count += 1
        low = min(low, c.phi)
        if c.phi < best[0]:
            best = (c.phi, float(times[k] + s * (times[k + 1] - times[k])), c.pair)
    return best, low, count, w


def dense_clearance(cm, times: np.ndarray, q: np.ndarray, step_m: float = STEP_M) -> tuple[TrackedClearance, Profile]:
    """The smallest clearance of a motion given at instants ``times`` (see the module doc), and its profile."""
    q = np.asarray(q, float)
    track = cm.tracker()
    c = track.clearance(q[0])
    best, count = (c.phi, float(times[0]), c.pair), 1
    lows, ws = np.empty(len(q) - 1), np.empty((len(q) - 1, q.shape[1]))
    for k in range(len(q) - 1):
        best, low, n, ws[k] = _scan(cm, times, q, k, track, step_m, False, best)
        lows[k] = min(low, c.phi) if k == 0 else low
        count += n
    prof = Profile(lows, ws, np.abs(np.diff(q, axis=0)))
    return TrackedClearance(float(best[0]), best[1], best[2], count), prof


def tracked_clearance(cm, planned: Profile, times: np.ndarray, q: np.ndarray, q_ref: np.ndarray,
                      step_m: float = STEP_M) -> TrackedClearance:
    """The smallest clearance of a tracked motion near a planned one with ``planned`` profile, to the same
    accuracy as :func:`dense_clearance` and exactly its answer but for samples that cannot be the smallest.

    On interval k no robot point of the tracked motion is farther from where the planned motion has it
    (at the same interval parameter) than B = motion_bound(w grown over the planned travel, the larger
    joint error of the interval's two ends; both motions are straight joint-space lines there, so the
    error is linear in between). So its clearance there is at least the planned interval's smallest
    sample less ``step_m`` (the samples are at most that far apart in robot motion) less 2 B (both bodies
    of a self-collision pair may move by B). The intervals
    are scanned densely in the order of that bound, until the bound reaches the smallest clearance found.
    A tracked motion that ends early (diverged) is scanned in full over its samples."""
    q, q_ref = np.asarray(q, float), np.asarray(q_ref, float)
    K = len(q) - 1
    err = np.abs(q - q_ref[:len(q)])
    e = np.maximum(err[:-1], err[1:])
    grown = cm.grown_weights(planned.weights[:K], planned.travel[:K])  # every interval's at once
    bound = planned.interval_min[:K] - step_m - 2.0 * cm.motion_bounds(grown, e)
    order = np.argsort(bound, kind="stable")
    best, count = (np.inf, 0.0, ("", "")), 0
    track = cm.tracker()
    last = None
    for k in order:
        if bound[k] >= best[0]:
            break
        best, _, n, _ = _scan(cm, times, q, int(k), track, step_m, last != k - 1, best)
        count += n
        last = int(k)
    return TrackedClearance(float(best[0]), best[1], best[2], count)
