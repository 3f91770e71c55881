"""Uniform time scaling of a midpoint trajectory, and the smallest one that meets the limits densely.

Scaling time by lambda >= 1 (t -> lambda t) keeps the path and the midpoint
equations (h -> lambda h) and maps qd -> qd / lambda, qdd -> qdd / lambda^2 and,
because the velocity terms of the inverse dynamics are quadratic in qd,
u -> g(q) + (u - g(q)) / lambda^2 exactly, at every instant. The optimal
control problem limits torques at the midpoints only (paper II-E), and the
velocity tuning's resampling can overshoot slightly; between the midpoints
the constant-acceleration motion can exceed the limit, and
:func:`stretch_to_limits` removes that by the smallest uniform slow-down.
This is the project's one time-stretch formula (:func:`stretch_factor`), used
by step (ii) per phase and by step (iii) on the whole motion.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..trajectory import MidpointTrajectory, Objective


def time_scale(model: pin.Model, traj: MidpointTrajectory, lam: float) -> MidpointTrajectory:
    """The trajectory slowed down uniformly by lam (every phase's h times lam)."""
    data = model.createData()
    qm, _ = traj.midpoint_state()
    g = np.array([pin.computeGeneralizedGravity(model, data, q) for q in qm])
    return MidpointTrajectory(traj.h * lam, traj.N, traj.q, traj.qd / lam, traj.qdd / lam**2,
                              g + (traj.u - g) / lam**2)


def interval_samples(traj: MidpointTrajectory, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, qd, qdd) at both ends of every interval and at equally spaced points at most dt apart
    inside it, each with that interval's constant acceleration (so a node is sampled twice, once
    with the acceleration before it and once with the one after)."""
    h = traj.interval_h
    m = np.maximum(1, np.ceil(h / dt - 1e-9).astype(int))  # sub-intervals per interval
    k = np.repeat(np.arange(len(h)), m + 1)
    first = np.concatenate([[0], np.cumsum(m + 1)[:-1]])
    j = np.arange(k.size) - np.repeat(first, m + 1)
    tau = (h[k] * j / m[k])[:, None]
    a = traj.qdd[k]
    qd = traj.qd[k] + a * tau
    q = traj.q[k] + traj.qd[k] * tau + 0.5 * a * tau**2
    return q, qd, a


def stretch_factor(tau: np.ndarray, g: np.ndarray, qd: np.ndarray, qd_max, u_max) -> float:
    """Smallest lambda > 0 with |qd| / lambda <= qd_max and |g + (tau - g) / lambda^2| <= u_max at
    every sample (rows), below 1 where the samples have room; inf if a sample over its limit has
    gravity alone beyond it (no slow-down helps).

    Per sample and joint the torque g + e mu, e = tau - g, mu = 1 / lambda^2, moves from g
    (mu = 0) along e, so it stays within the limit for mu <= room / e with room = u_max - g
    (e > 0) or -u_max - g (e < 0): lambda^2 >= e / room. Samples whose gravity is already
    beyond the limit while tau is not are left out (no uniform scale is the remedy there).
    """
    u_max = np.broadcast_to(np.asarray(u_max, float), np.shape(tau))
    lam2 = float(np.max((np.abs(qd) / qd_max) ** 2, initial=0.0))
    e = tau - g
    room = np.where(e > 0, u_max - g, -u_max - g)
    valid = room * np.sign(e) > 0
    if np.any((np.abs(tau) > u_max) & ~valid):
        return float("inf")
    with np.errstate(divide="ignore", invalid="ignore"):
        need = np.where(valid, e / room, 0.0)
    return float(np.sqrt(max(lam2, float(np.max(need, initial=0.0)))))


def limit_scale(model: pin.Model, traj: MidpointTrajectory, qd_max, u_max, dt: float = 1e-3) -> float:
    """:func:`stretch_factor` over the samples of :func:`interval_samples` and the midpoint-rule
    torques u (with gravity at the midpoint configurations): the smallest uniform time scale with
    velocity and torque within their limits everywhere it looks (< 1: room to speed up)."""
    if traj.duration <= 0:
        return 1.0
    data = model.createData()
    q, qd, qdd = interval_samples(traj, dt)
    qm, _ = traj.midpoint_state()
    tau = np.array([pin.rnea(model, data, q[i], qd[i], qdd[i]) for i in range(len(q))] + list(traj.u))
    g = np.array([pin.computeGeneralizedGravity(model, data, x) for x in list(q) + list(qm)])
    return stretch_factor(tau, g, qd, np.asarray(qd_max, float), np.asarray(u_max, float))


def required_stretch(model: pin.Model, traj: MidpointTrajectory, qd_max, u_max, dt: float = 1e-3) -> float:
    """Smallest lambda >= 1 after which velocity and torque are within limits at every sample of
    :func:`interval_samples` (1.0 if none is needed; inf if no slow-down can help)."""
    lam = limit_scale(model, traj, qd_max, u_max, dt)
    return 1.0 if lam <= 1.0 else lam * (1 + 1e-9)


def objective_scale(model: pin.Model, traj: MidpointTrajectory, objective: Objective) -> float:
    """The time scale lambda > 0 that minimises the objective of ``time_scale(traj, lambda)``
    (0.0 if it decreases all the way down, as for the pure time objective).

    With mu = 1 / lambda^2 every midpoint torque is g + e mu and velocity qd / lambda, so
    J(lambda) = alpha lambda + beta / lambda + gamma / lambda^3 + const with
    alpha = T + sum h (g^T R g + q^T Q_qq q), beta = sum h (2 g^T R e + qd^T Q_vv qd),
    gamma = sum h e^T R e >= 0 (the q-qd cross term of Q is the constant);
    J' = alpha - beta mu - 3 gamma mu^2 has one positive root in mu, the minimiser.
    """
    if traj.duration <= 0:
        return 1.0
    data = model.createData()
    qm, vm = traj.midpoint_state()
    g = np.array([pin.computeGeneralizedGravity(model, data, q) for q in qm])
    e = traj.u - g
    n = traj.n_joints
    R = objective.R_matrix(n)
    h = traj.interval_h
    alpha = traj.duration + float(np.sum(h * np.einsum("ij,jk,ik->i", g, R, g)))
    beta = 2.0 * float(np.sum(h * np.einsum("ij,jk,ik->i", g, R, e)))
    gamma = float(np.sum(h * np.einsum("ij,jk,ik->i", e, R, e)))
    if objective.Q is not None:
        Q = np.asarray(objective.Q, float)
        alpha += float(np.sum(h * np.einsum("ij,jk,ik->i", qm, Q[:n, :n], qm)))
        beta += float(np.sum(h * np.einsum("ij,jk,ik->i", vm, Q[n:, n:], vm)))
    if gamma > 0:
        mu = (-beta + np.sqrt(beta * beta + 12.0 * gamma * alpha)) / (6.0 * gamma)
    elif beta > 0:
        mu = alpha / beta
    else:
        return 0.0
    return float(1.0 / np.sqrt(mu))


def stretch_to_limits(model: pin.Model, traj: MidpointTrajectory, qd_max, u_max,
                      dt: float = 1e-3) -> tuple[MidpointTrajectory, float]:
    """(traj slowed down by :func:`required_stretch`, lambda); traj itself if none is needed or possible."""
    lam = required_stretch(model, traj, qd_max, u_max, dt)
    if lam <= 1.0 + 1e-9 or not np.isfinite(lam):
        return traj, lam
    return time_scale(model, traj, lam), lam
