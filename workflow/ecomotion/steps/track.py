"""Tracking of one station's motions at one weight: every segment's optimised motion, LQR and PD, perturbed.

One row per segment, controller and perturbation (:data:`ecomotion.results.columns.TRACKING`) with
the motion's verdict against settings.tracking.min_clearance_m (:func:`ecomotion.tracking.evaluate.verdicts`),
and the LQR's gain schedule of every segment with its reference and feedforward
(:data:`ecomotion.results.columns.GAINS`). The optimised motion files are read, never changed: a
flagged or refused motion is a verdict in these tables (and, refused, in the run's end summary).
"""

from __future__ import annotations

import logging
import time

import numpy as np

from ..results.columns import TRACKING
from ..tracking.evaluate import TrackingSettings, track_motion, verdicts
from ..tracking.plant import Payload

log = logging.getLogger("ecomotion")


def gain_columns(segment: int, motion) -> dict[str, np.ndarray]:
    """The gain schedule of one segment as columns: instant, time, reference, feedforward, K entries."""
    ref, K = motion.reference, motion.lqr.gains
    q, qd, _ = ref.sample(ref.times)
    n = q.shape[1]
    cols = {"segment": np.full(len(K), segment, np.int64), "k": np.arange(len(K), dtype=np.int64),
            "t_s": ref.times[:len(K)]}
    cols |= {f"q{j + 1}_rad": q[:, j] for j in range(n)}
    cols |= {f"qd{j + 1}_rad_s": qd[:, j] for j in range(n)}
    cols |= {f"u_ff{j + 1}_nm": motion.tau_ff[:, j] for j in range(n)}
    for i in range(n):
        cols |= {f"k{i + 1}_q{j + 1}": K[:, i, j] for j in range(n)}
        cols |= {f"k{i + 1}_qd{j + 1}": K[:, i, n + j] for j in range(n)}
    return cols


def track_step(cell, payload: Payload, motions: list, c_e: float, settings: TrackingSettings):
    """Every segment's motion tracked; ``motions``: (segment, trajectory or None, its file's status) in cycle
    order. Returns the rows (verdicts included) and the gain columns of every tracked segment."""
    rows, gains = [], []
    for segment, traj, status in motions:
        base = {"segment": segment, "c_e": c_e, "motion_status": status}
        if traj is None:
            rows.append(base | {"status": "no_motion", "controller": "", "perturbation": "",
                                "reason": f"the optimised motion's file has no trajectory (status {status})"})
            continue
        t0 = time.perf_counter()
        m = track_motion(cell, payload, traj, settings)
        rows += [base | {"travel_time_s": traj.duration} | r for r in m.rows]
        gains.append(gain_columns(segment, m))
        worst = min(r["min_clearance_m"] for r in m.rows)
        log.info("seg%02d: %d simulations in %.1f s, largest TCP deviation %.2f mm, smallest tracked clearance "
                 "%.2f mm (planned %.2f mm)", segment, len(m.rows), time.perf_counter() - t0,
                 1e3 * max(r["max_tcp_deviation_m"] for r in m.rows), 1e3 * worst,
                 1e3 * m.rows[0]["planned_clearance_m"])
    tracked = [r for r in rows if r["status"] != "no_motion"]
    judged = verdicts(tracked, settings.min_clearance_m, settings.on_violation) if tracked else []
    it = iter(judged)
    out = [next(it) if r["status"] != "no_motion" else r for r in rows]
    return [TRACKING.row(**r) for r in out], gains
