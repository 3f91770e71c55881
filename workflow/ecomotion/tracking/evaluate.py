"""One planned motion tracked by LQR and by PD on every perturbed arm: the deviations and the clearance.

:func:`track_motion` builds the reference (the nominal feedforward on the controller grid), the
LQR's gain schedule and the PD's, simulates both controllers on every arm of the perturbation set
and measures each tracked motion (:mod:`.measure`). :func:`verdicts` judges a motion by its worst
perturbation against settings.tracking.min_clearance_m.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from ..dynamics.trajectory import MidpointTrajectory
from .lqr import GainSchedule, LqrWeights, PdGains, lqr_schedule, pd_schedule
from .measure import dense_clearance, deviation, tracked_clearance
from .perturb import DEFAULT_RANGES, Perturbation, perturbations
from .plant import Payload, nominal_plant
from .simulate import HOLD_S, PERIOD_S, Reference, integration_steps, simulate

CONTROLLERS = ("lqr", "pd")
#: a row's status: its simulation ran (ok) or a joint error grew beyond DIVERGED_RAD (diverged)
OK, DIVERGED = "ok", "diverged"
#: a motion's verdict (its worst perturbation against min_clearance_m): ok, flagged or refused
VERDICT_OK, FLAGGED, REFUSED = "ok", "flagged", "refused"
ON_VIOLATION = {"flag": FLAGGED, "refuse": REFUSED}


@dataclass(frozen=True)
class TrackingSettings:
    """settings.tracking as the tracking job uses it (the station schema documents every field)."""

    enabled: bool = True
    period_s: float = PERIOD_S
    hold_s: float = HOLD_S
    bandwidth_hz: float = 10.0  # of both the LQR (its weights) and the PD
    damping: float = 1.0
    perturbations: str = "extremes"
    samples: int = 20
    seed: int = 0
    ranges: dict = field(default_factory=lambda: dict(DEFAULT_RANGES))
    min_clearance_m: float = 0.0
    on_violation: str = "flag"

    @classmethod
    def of(cls, spec: dict | None) -> "TrackingSettings":
        spec = dict(spec or {})
        spec["ranges"] = DEFAULT_RANGES | dict(spec.get("ranges") or {})
        return cls(**spec)

    def arms(self) -> list[Perturbation]:
        return perturbations(self.perturbations, self.ranges, self.samples, self.seed)


@dataclass(frozen=True)
class TrackedMotion:
    """The rows of one motion (one per controller and perturbation) and the LQR's gain schedule."""

    rows: list
    reference: Reference
    lqr: GainSchedule
    tau_ff: np.ndarray  # (K + 1, n) the feedforward at the controller instants [Nm]


def track_motion(cell, payload: Payload, traj: MidpointTrajectory, settings: TrackingSettings,
                 arms: list[Perturbation] | None = None) -> TrackedMotion:
    """Every controller on every arm of ``arms`` (default: the settings' set) for one planned motion."""
    robot = cell.robot
    cm = cell.collision_model()
    nominal = nominal_plant(robot)
    ref = Reference(traj, nominal, settings.period_s, settings.hold_s)
    q_r, qd_r, tau_ff, times = ref.grid()
    schedules = {"lqr": lqr_schedule(nominal, q_r, qd_r, tau_ff, ref.period_s, robot.u_max,
                                     LqrWeights(settings.bandwidth_hz, settings.damping)),
                 "pd": pd_schedule(nominal, q_r, ref.period_s, PdGains(settings.bandwidth_hz, settings.damping))}
    steps = integration_steps(ref)
    planned, profile = dense_clearance(cm, times, q_r)
    end = int(np.searchsorted(times, traj.duration - 1e-12))  # the first instant at or after the motion's end
    rows = []
    for arm in (settings.arms() if arms is None else arms):
        plant = arm.plant(robot, payload)
        for name in CONTROLLERS:
            t0 = time.perf_counter()
            tr = simulate(ref, plant, schedules[name], robot.u_max, arm.delay, steps)
            dev = deviation(robot, tr.times, tr.q, tr.q_ref)
            clr = tracked_clearance(cm, profile, tr.times, tr.q, tr.q_ref)
            end_dev = deviation(robot, tr.times[end:end + 1], tr.q[end:end + 1], tr.q_ref[end:end + 1]) \
                if end < len(tr.q) else None
            rows.append({"controller": name, "perturbation": arm.name, "payload_mass_factor": arm.payload_mass,
                         "com_shift_m": float(np.linalg.norm(arm.com_shift)), "friction_factor": arm.friction,
                         "rotor_inertia_factor": arm.rotor_inertia, "delay_periods": arm.delay,
                         "status": DIVERGED if tr.diverged else OK,
                         "max_joint_deviation_rad": dev.joint_rad, "deviation_joint": dev.joint + 1,
                         "max_tcp_deviation_m": dev.tcp_m, "max_tcp_deviation_t_s": dev.t_s,
                         "end_tcp_deviation_m": end_dev.tcp_m if end_dev is not None else np.nan,
                         "planned_clearance_m": planned.min_clearance_m, "min_clearance_m": clr.min_clearance_m,
                         "clearance_loss_m": planned.min_clearance_m - clr.min_clearance_m,
                         "min_clearance_t_s": clr.t_s, "closest_pair": " / ".join(clr.pair),
                         "clearance_required_m": cm.d_c, "clearance_samples": clr.samples,
                         "saturated_periods": tr.saturated, "simulation_time_s": time.perf_counter() - t0})
    return TrackedMotion(rows, ref, schedules["lqr"], tau_ff)


def verdicts(rows: list[dict], min_clearance_m: float, on_violation: str = "flag") -> list[dict]:
    """``rows`` with each motion's (segment's and controller's) verdict: ``ok`` where its tracked clearance
    stays at least ``min_clearance_m`` on every arm and no simulation diverged, else flagged or refused
    (``on_violation``: flag or refuse); its worst tracked clearance in ``worst_clearance_m``."""
    if on_violation not in ON_VIOLATION:
        raise ValueError(f"settings.tracking.on_violation: '{on_violation}' is not one of flag, refuse")
    worst: dict = {}
    for r in rows:
        key = (r.get("segment"), r["controller"])
        c = r["min_clearance_m"] if r["status"] == OK else -np.inf
        worst[key] = min(worst.get(key, np.inf), c)
    out = []
    for r in rows:
        w = worst[(r.get("segment"), r["controller"])]
        bad = not w >= min_clearance_m
        out.append({**r, "worst_clearance_m": w, "min_clearance_allowed_m": float(min_clearance_m),
                    "verdict": ON_VIOLATION[on_violation] if bad else VERDICT_OK})
    return out
