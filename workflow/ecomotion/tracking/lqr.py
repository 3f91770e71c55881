"""Time-varying LQR along a planned motion: linearisation, zero-order hold and the Riccati recursion.

The error dynamics about the reference x_r(t) = (q_r, qd_r) with the feedforward tau_ff(t) (the
nominal inverse dynamics of the planned motion) is linearised at every controller instant t_k = k T,
``dx' = A_k dx + B_k du`` (:meth:`~ecomotion.tracking.plant.Plant.linearize`), discretised with a
zero-order hold over the period T (the drive holds the feedback torque for one period):
``[[Ad, Bd], [0, I]] = expm([[A, B], [0, 0]] T)``. The finite-horizon LQR minimises

    sum_k  T (dx_k' Q dx_k + du_k' R du_k)  +  dx_K' P_K dx_K,

Q = diag(1/e_q^2, 1/e_qd^2), R = diag(1/u_max^2) (Bryson's rule: an error of e_q [rad] in a joint costs
as much as that joint's full torque), with the error scales of a bandwidth and a damping ratio
(:class:`LqrWeights`, :func:`weight_matrices`; by default 10 Hz and 1, the PD's): for decoupled joints
the LQR would be the PD; what it adds is the coupling of the joints (the full mass matrix), the
linearised gravity, Coriolis and friction terms and the look-ahead of the finite horizon. The terminal P_K is the stationary
(discrete algebraic Riccati) solution at the motion's end, so the gain at the end is the one that
holds the arm at its end configuration, and the recursion

    K_k = (R T + Bd' P_{k+1} Bd)^-1 Bd' P_{k+1} Ad,   P_k = Q T + Ad' P_{k+1} (Ad - Bd K_k)

runs backwards on the controller grid. The feedback is du_k = -K_k (x_k - x_r(t_k)).

The PD gains of an industrial servo loop are a gain schedule of the same form (:func:`pd_schedule`),
diagonal: Kp_j = omega^2 M_jj, Kd_j = 2 zeta omega M_jj with the joint's inertia (rotor included) at
the planned configuration.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

from .plant import Plant


@dataclass(frozen=True)
class LqrWeights:
    """The LQR's weights as a bandwidth [Hz] and damping ratio (see :func:`weight_matrices`)."""

    bandwidth_hz: float = 10.0
    damping: float = 1.0


@dataclass(frozen=True)
class PdGains:
    """An industrial position loop: bandwidth [Hz] and damping ratio of every joint's PD."""

    bandwidth_hz: float = 10.0
    damping: float = 1.0


@dataclass(frozen=True)
class GainSchedule:
    """Feedback gains on a controller grid: du_k = -gains[k] (x_k - x_r(t_k)), x = (q, qd)."""

    controller: str  # "lqr" or "pd"
    period_s: float
    gains: np.ndarray  # (K + 1, n, 2 n)

    @property
    def times(self) -> np.ndarray:
        return np.arange(len(self.gains)) * self.period_s


def discretize(A: np.ndarray, B: np.ndarray, T: float) -> tuple[np.ndarray, np.ndarray]:
    """Zero-order hold of x' = A x + B u over T: (Ad, Bd)."""
    nx, nu = B.shape
    E = np.zeros((nx + nu, nx + nu))
    E[:nx, :nx], E[:nx, nx:] = A, B
    F = sla.expm(E * T)
    return F[:nx, :nx], F[:nx, nx:]


def weight_matrices(weights: LqrWeights, u_max: np.ndarray, inertia: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(Q, R) by Bryson's rule, R = diag(1/u_max^2), Q = diag(1/e_q^2, 1/e_qd^2) with the error scales
    e_q,j = u_max,j / (J_j omega^2) and e_qd,j = u_max,j / (sqrt(4 zeta^2 - 2) J_j omega) [rad, rad/s]: for a
    single joint of inertia J_j (``inertia``, rotor included) the continuous LQR is then the critically
    damped loop of bandwidth omega (poles at -omega for zeta = 1), the PD's (:class:`PdGains`)."""
    w = 2.0 * np.pi * weights.bandwidth_hz
    u_max, J = np.asarray(u_max, float), np.asarray(inertia, float)
    e_q = u_max / (J * w * w)
    e_qd = u_max / (np.sqrt(max(4.0 * weights.damping ** 2 - 2.0, 1e-6)) * J * w)
    return np.diag(np.concatenate([e_q ** -2.0, e_qd ** -2.0])), np.diag(u_max ** -2.0)


def riccati_gains(Ad: np.ndarray, Bd: np.ndarray, Q: np.ndarray, R: np.ndarray, P_end: np.ndarray) -> np.ndarray:
    """K_k of the finite-horizon recursion on (Ad_k, Bd_k), k = 0..K-1, and K_K of P_end itself:
    (K + 1, n, 2 n)."""
    steps = len(Ad)
    n = Bd.shape[2]
    out = np.empty((steps + 1, n, Ad.shape[1]))
    P = P_end
    out[steps] = np.linalg.solve(R + Bd[-1].T @ P @ Bd[-1], Bd[-1].T @ P @ Ad[-1])
    for k in range(steps - 1, -1, -1):
        A, B = Ad[k], Bd[k]
        BtP = B.T @ P
        K = np.linalg.solve(R + BtP @ B, BtP @ A)
        P = Q + A.T @ P @ (A - B @ K)
        P = 0.5 * (P + P.T)
        out[k] = K
    return out


def lqr_schedule(plant: Plant, q_ref: np.ndarray, qd_ref: np.ndarray, tau_ff: np.ndarray, period_s: float,
                 u_max: np.ndarray, weights: LqrWeights = LqrWeights()) -> GainSchedule:
    """The time-varying LQR along a reference sampled on the controller grid (K + 1 instants, the last one
    the held end state): linearised on ``plant`` (the nominal one), ZOH over ``period_s``."""
    Q, R = weight_matrices(weights, u_max, np.diag(plant.mass_matrix(q_ref[0])))
    Qd, Rd = Q * period_s, R * period_s
    Ads, Bds = [], []
    for q, qd, tau in zip(q_ref, qd_ref, tau_ff):
        Ad, Bd = discretize(*plant.linearize(q, qd, tau), period_s)
        Ads.append(Ad)
        Bds.append(Bd)
    P_end = sla.solve_discrete_are(Ads[-1], Bds[-1], Qd, Rd)
    return GainSchedule("lqr", period_s, riccati_gains(np.array(Ads[:-1]), np.array(Bds[:-1]), Qd, Rd, P_end))


def pd_schedule(plant: Plant, q_ref: np.ndarray, period_s: float, gains: PdGains = PdGains()) -> GainSchedule:
    """Every joint's PD on the controller grid, scaled by its inertia M_jj(q_r(t_k)) (rotor inertia included)."""
    w = 2.0 * np.pi * gains.bandwidth_hz
    n = plant.n
    out = np.zeros((len(q_ref), n, 2 * n))
    for k, q in enumerate(q_ref):
        J = np.diag(plant.mass_matrix(q))
        out[k, :, :n] = np.diag(w * w * J)
        out[k, :, n:] = np.diag(2.0 * gains.damping * w * J)
    return GainSchedule("pd", period_s, out)
