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

With the drive model's friction (:class:`ecomotion.dynamics.friction.Friction`) the
torque of every instant splits into G = g(q) + F_c sign(qd), which a slow-down
keeps (sign(qd / lambda) = sign(qd)), the viscous part V = F_v qd, which scales
with nu = 1 / lambda, and the rest E (inertia, rotor, velocity products), which
scales with nu^2:

    u(lambda) = G + V nu + E nu^2

exactly. Every function below takes ``friction`` (None: none, the formulas above).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..dynamics import torque_rate
from ..dynamics.friction import Friction, active, inside_velocity, rnea_rows
from ..dynamics.objective import Objective, evaluate
from ..dynamics.torque_rate import TorqueRateLimit
from ..dynamics.trajectory import MidpointTrajectory


def _split(model: pin.Model, q: np.ndarray, qd: np.ndarray, tau: np.ndarray, friction: Friction | None,
           direction: np.ndarray | None = None):
    """(G, V, E) of torques tau at states (q, qd) (rows): tau = G + V + E, u(lambda) = G + V nu + E nu^2
    (the Coulomb sign from ``direction`` where given)."""
    data = model.createData()
    g = np.array([pin.computeGeneralizedGravity(model, data, x) for x in q]).reshape(np.shape(tau))
    if friction is None:
        return g, np.zeros_like(g), tau - g
    G = g + friction.coulomb * np.sign(qd if direction is None else direction)
    V = friction.viscous * qd
    return G, V, tau - G - V


def time_scale(model: pin.Model, traj: MidpointTrajectory, lam: float,
               friction: Friction | None = None) -> MidpointTrajectory:
    """The trajectory slowed down uniformly by lam (every phase's h times lam)."""
    friction = active(friction)
    if friction is not None:
        qm, vm = traj.midpoint_state()
        G, V, E = _split(model, qm, vm, traj.u, friction)
        return MidpointTrajectory(traj.h * lam, traj.N, traj.q, traj.qd / lam, traj.qdd / lam**2,
                                  G + V / lam + E / lam**2)
    data = model.createData()
    qm, _ = traj.midpoint_state()
    g = np.array([pin.computeGeneralizedGravity(model, data, q) for q in qm])
    return MidpointTrajectory(traj.h * lam, traj.N, traj.q, traj.qd / lam, traj.qdd / lam**2,
                              g + (traj.u - g) / lam**2)


def interval_samples(traj: MidpointTrajectory, dt: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(q, qd, qdd) at both ends of every interval and at equally spaced points at most dt apart
    inside it, each with that interval's constant acceleration (so a node is sampled twice, once
    with the acceleration before it and once with the one after)."""
    return _samples(traj, dt)[:3]


def _samples(traj: MidpointTrajectory, dt: float):
    """:func:`interval_samples` and the Coulomb direction of every sample (:func:`~ecomotion.dynamics.friction.inside_velocity`)."""
    h = traj.interval_h
    m = np.maximum(1, np.ceil(h / dt - 1e-9).astype(int))  # sub-intervals per interval
    k = np.repeat(np.arange(len(h)), m + 1)
    first = np.concatenate([[0], np.cumsum(m + 1)[:-1]])
    j = np.arange(k.size) - np.repeat(first, m + 1)
    tau = (h[k] * j / m[k])[:, None]
    a = traj.qdd[k]
    qd = traj.qd[k] + a * tau
    q = traj.q[k] + traj.qd[k] * tau + 0.5 * a * tau**2
    return q, qd, a, inside_velocity(qd, a, tau[:, 0], h[k])


def stretch_factor(tau: np.ndarray, g: np.ndarray, qd: np.ndarray, qd_max, u_max) -> float:
    """Smallest lambda > 0 with |qd| / lambda <= qd_max and |g + (tau - g) / lambda^2| <= u_max at
    every sample (rows), below 1 where the samples have room; inf if no lambda meets them all.

    Per sample and joint the torque g + e mu, e = tau - g, mu = 1 / lambda^2, moves along e from g
    (mu = 0, infinitely slow) through tau (mu = 1), so the limit holds on an interval of mu:
    [(-u_max - g) / e, (u_max - g) / e] for e > 0, mirrored for e < 0, everything or nothing for
    e = 0. The velocity limits bound mu from above too. The smallest lambda is the largest mu
    that every sample's interval holds; where gravity alone is beyond a limit, slowing down moves
    the torque towards it, so that sample bounds lambda from above and the intersection can be empty.
    """
    u_max = np.broadcast_to(np.asarray(u_max, float), np.shape(tau))
    e = tau - g
    with np.errstate(divide="ignore", invalid="ignore"):
        a, b = (-u_max - g) / e, (u_max - g) / e
        lo = np.where(e > 0, a, np.where(e < 0, b, -np.inf))
        hi = np.where(e > 0, b, np.where(e < 0, a, np.inf))
    if np.any((e == 0) & (np.abs(g) > u_max)):
        return float("inf")
    with np.errstate(divide="ignore"):
        mu_v = float(np.min((qd_max / np.abs(qd)) ** 2, initial=np.inf))
    mu = min(float(np.min(hi, initial=np.inf)), mu_v)
    if mu <= 0 or mu < float(np.max(lo, initial=-np.inf)):
        return float("inf")
    return 0.0 if mu == np.inf else float(1.0 / np.sqrt(mu))


def friction_stretch_factor(G: np.ndarray, V: np.ndarray, E: np.ndarray, qd: np.ndarray, qd_max, u_max) -> float:
    """:func:`stretch_factor` for torques u(nu) = G + V nu + E nu^2, nu = 1 / lambda (rows: samples):
    the smallest lambda > 0 such that every sample stays within its limits for all nu in (0, 1 / lambda];
    inf if a sample over its limit has G beyond it.

    Per sample, joint and side the torque reaches the bound where E nu^2 + V nu = c, c = u_max - G
    (upper side; the lower side with -E, -V and c = u_max + G), first at the positive root
    nu* = 2 c / (V + sqrt(V^2 + 4 E c)) (inf where there is none). Samples whose G is beyond the
    limit while their torque is not bound lambda from above: the answer is inf if the scale the
    others need takes one of them over its limit.
    """
    u_max = np.broadcast_to(np.asarray(u_max, float), np.shape(E))
    tau = G + V + E
    nu = np.inf
    vel = np.abs(qd) / qd_max
    if np.any(vel > 0):
        nu = float(1.0 / np.max(vel))
    for sign in (1.0, -1.0):
        c = u_max - sign * G
        e, v = sign * E, sign * V
        valid = c > 0
        if np.any((sign * tau > u_max) & ~valid):
            return float("inf")
        disc = v * v + 4.0 * e * np.where(valid, c, 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            den = v + np.sqrt(np.maximum(disc, 0.0))
            root = np.where(valid & (disc >= 0) & (den > 0), 2.0 * c / den, np.inf)
        nu = min(nu, float(np.min(root, initial=np.inf)))
    if not nu > 0:
        return float("inf")
    if np.isfinite(nu):
        # where G is beyond a limit, slowing down moves the torque towards it: the scale found
        # for the other samples must keep these within their limits too, or no scale does
        # (the exact interval of nu, as stretch_factor has it, is not needed: this is the safe side)
        at = G + V * nu + E * nu * nu
        if np.any((np.abs(G) > u_max) & (np.abs(at) > u_max * (1 + 1e-12))):
            return float("inf")
    return float(1.0 / nu)


def rate_scale(model: pin.Model, traj: MidpointTrajectory, rate: TorqueRateLimit,
               friction: Friction | None = None) -> float:
    """The smallest uniform time scale with the torque profile's rate within ``rate`` (< 1: room to speed up):
    :func:`ecomotion.torque_rate.rate_stretch` on the profile's samples (:func:`ecomotion.torque_rate.profile`),
    each midpoint's link-side torque split as g(q) + (tau_link - g(q)) nu^2, the holds g(q) as they are."""
    if traj.duration <= 0 or len(traj.qdd) == 0:
        return 0.0
    qm, _ = traj.midpoint_state()
    g = torque_rate.gravity_rows(model, qm)
    tau = torque_rate.link_torques(model, traj, active(friction))
    times, _, holds, order = torque_rate.profile_parts(model, traj)
    G = np.vstack([g, holds])[order]
    E = np.vstack([tau - g, np.zeros_like(holds)])[order]
    return torque_rate.rate_stretch(times, G, E, rate.limits)


def limit_scale(model: pin.Model, traj: MidpointTrajectory, qd_max, u_max, dt: float = 1e-3,
                friction: Friction | None = None, rate: TorqueRateLimit | None = None) -> float:
    """:func:`stretch_factor` over the samples of :func:`interval_samples` and the midpoint-rule
    torques u (with gravity at the midpoint configurations): the smallest uniform time scale with
    velocity and torque within their limits everywhere it looks (< 1: room to speed up); with
    ``rate`` also the torque profile's rate (:func:`rate_scale`)."""
    if traj.duration <= 0:
        return 1.0
    lam = _limit_scale(model, traj, qd_max, u_max, dt, friction)
    return max(lam, rate_scale(model, traj, rate, friction)) if rate is not None else lam


def _limit_scale(model, traj, qd_max, u_max, dt, friction) -> float:
    friction = active(friction)
    data = model.createData()
    q, qd, qdd, direction = _samples(traj, dt)
    qm, vm = traj.midpoint_state()
    if friction is not None:
        tau = np.vstack([rnea_rows(model, data, q, qd, qdd, friction, direction), traj.u])
        G, V, E = _split(model, np.vstack([q, qm]), np.vstack([qd, vm]), tau, friction, np.vstack([direction, vm]))
        return friction_stretch_factor(G, V, E, qd, np.asarray(qd_max, float), np.asarray(u_max, float))
    tau = np.array([pin.rnea(model, data, q[i], qd[i], qdd[i]) for i in range(len(q))] + list(traj.u))
    g = np.array([pin.computeGeneralizedGravity(model, data, x) for x in list(q) + list(qm)])
    return stretch_factor(tau, g, qd, np.asarray(qd_max, float), np.asarray(u_max, float))


def required_stretch(model: pin.Model, traj: MidpointTrajectory, qd_max, u_max, dt: float = 1e-3,
                     friction: Friction | None = None, rate: TorqueRateLimit | None = None) -> float:
    """Smallest lambda >= 1 after which velocity and torque are within limits at every sample of
    :func:`interval_samples`, and the torque rate within ``rate`` (1.0 if none is needed; inf if no
    slow-down can help)."""
    lam = limit_scale(model, traj, qd_max, u_max, dt, friction, rate)
    return 1.0 if lam <= 1.0 else lam * (1 + 1e-9)


def best_scale(model: pin.Model, traj: MidpointTrajectory, objective: Objective, lam_min: float,
               friction: Friction | None = None) -> float:
    """The time scale lambda >= lam_min that minimises the objective of ``time_scale(traj, lambda)``.

    With neither friction nor an electrical term it is max(lam_min, :func:`objective_scale`)
    (closed form); otherwise the objective of u(lambda) = G + V nu + E nu^2 (see the module
    docstring) is minimised numerically over [lam_min, 4 max(lam_min, 1)] (bounded Brent, to 1e-10
    relative in lambda): J(lambda) = lambda T + sum h lambda L(u(lambda), qd / lambda) is smooth
    and has one minimum on the scales that matter here (those near 1 of a solved phase).
    """
    friction = active(friction)
    if friction is None and not objective.electrical:
        return max(lam_min, objective_scale(model, traj, objective))
    if traj.duration <= 0:
        return lam_min
    qm, vm = traj.midpoint_state()
    G, V, E = _split(model, qm, vm, traj.u, friction)

    def J(lam: float) -> float:
        scaled = MidpointTrajectory(traj.h * lam, traj.N, traj.q, traj.qd / lam, traj.qdd / lam**2,
                                    G + V / lam + E / lam**2)
        return evaluate(scaled, objective).objective

    hi = 4.0 * max(lam_min, 1.0)
    lam = float(bounded_minimum(J, lam_min, hi, xatol=1e-10 * hi))
    return lam if J(lam) < J(lam_min) else lam_min


def bounded_minimum(f, a: float, b: float, xatol: float = 1e-5, maxiter: int = 500) -> float:
    """The x in [a, b] that bounded Brent (golden sections and parabolic steps) finds for the minimum of
    f: scipy.optimize.minimize_scalar(f, bounds=(a, b), method="bounded", options={"xatol": xatol})'s
    ``x``, step for step (scipy 1.x, ``_minimize_scalar_bounded``, BSD-3-Clause; the same arithmetic,
    so the same floats: tests/unit/test_retime.py compares them). Here because importing
    scipy.optimize was 0.45 s of CPU in every tuning job with friction (docs/performance.md, "Overhead")."""
    if not (np.isfinite(a) and np.isfinite(b)):
        raise ValueError("Optimization bounds must be finite scalars.")
    if a > b:
        raise ValueError("The lower bound exceeds the upper bound.")
    sqrt_eps = np.sqrt(2.2e-16)
    golden_mean = 0.5 * (3.0 - np.sqrt(5.0))
    fulc = a + golden_mean * (b - a)
    nfc, xf = fulc, fulc
    rat = e = 0.0
    x = xf
    fx = f(x)
    num = 1
    ffulc = fnfc = fx
    xm = 0.5 * (a + b)
    tol1 = sqrt_eps * np.abs(xf) + xatol / 3.0
    tol2 = 2.0 * tol1
    while np.abs(xf - xm) > (tol2 - 0.5 * (b - a)):
        golden = 1
        if np.abs(e) > tol1:  # a parabolic fit
            golden = 0
            r = (xf - nfc) * (fx - ffulc)
            q = (xf - fulc) * (fx - fnfc)
            p = (xf - fulc) * q - (xf - nfc) * r
            q = 2.0 * (q - r)
            if q > 0.0:
                p = -p
            q = np.abs(q)
            r = e
            e = rat
            if (np.abs(p) < np.abs(0.5 * q * r)) and (p > q * (a - xf)) and (p < q * (b - xf)):  # acceptable
                rat = (p + 0.0) / q
                x = xf + rat
                if ((x - a) < tol2) or ((b - x) < tol2):
                    si = np.sign(xm - xf) + ((xm - xf) == 0)
                    rat = tol1 * si
            else:
                golden = 1
        if golden:  # a golden-section step
            e = a - xf if xf >= xm else b - xf
            rat = golden_mean * e
        si = np.sign(rat) + (rat == 0)
        x = xf + si * np.maximum(np.abs(rat), tol1)
        fu = f(x)
        num += 1
        if fu <= fx:
            if x >= xf:
                a = xf
            else:
                b = xf
            fulc, ffulc = nfc, fnfc
            nfc, fnfc = xf, fx
            xf, fx = x, fu
        else:
            if x < xf:
                a = x
            else:
                b = x
            if (fu <= fnfc) or (nfc == xf):
                fulc, ffulc = nfc, fnfc
                nfc, fnfc = x, fu
            elif (fu <= ffulc) or (fulc == xf) or (fulc == nfc):
                fulc, ffulc = x, fu
        xm = 0.5 * (a + b)
        tol1 = sqrt_eps * np.abs(xf) + xatol / 3.0
        tol2 = 2.0 * tol1
        if num >= maxiter:
            break
    return xf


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
                      dt: float = 1e-3, friction: Friction | None = None,
                      rate: TorqueRateLimit | None = None) -> tuple[MidpointTrajectory, float]:
    """(traj slowed down by :func:`required_stretch`, lambda); traj itself if none is needed or possible."""
    lam = required_stretch(model, traj, qd_max, u_max, dt, friction, rate)
    if lam <= 1.0 + 1e-9 or not np.isfinite(lam):
        return traj, lam
    return time_scale(model, traj, lam, friction), lam
