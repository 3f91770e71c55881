"""The discrete trajectory of the paper's section II-E and its one evaluator.

A segment's motion is a sequence of P phases; phase p has N intervals of equal
duration h_p [s]. Positions q [rad] and velocities qd [rad/s] live on the
P*N + 1 nodes (consecutive phases share their knot node); accelerations qdd
[rad/s^2] and torques u [Nm] live on the P*N interval midpoints (implicit
midpoint rule):

    q_{i+1} - q_i   = h (qd_i + qd_{i+1}) / 2
    qd_{i+1} - qd_i = h qdd_{i+1/2}
    u_{i+1/2}       = f_ID((q_i + q_{i+1})/2, (qd_i + qd_{i+1})/2, qdd_{i+1/2})

Between nodes the motion is read as constant acceleration qdd_{i+1/2}, so q is
quadratic in time on each interval; this is consistent with the first two
equations exactly. Velocity-tuned and optimised results are both of this type
and are measured by the same :func:`evaluate`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .energy import Motors, joint_power


@dataclass(frozen=True)
class Objective:
    """J = (t_f - t_s) + sum_i h_i L_i with L = x^T Q x + u^T R u at the midpoints, + c_el E_el.

    The paper's default (section III) is Q = 0, R = c_e I, i.e. L = c_e u^T u.
    Q is 2n x 2n over x = [q, qd] (midpoint state), R is n x n; None means zero
    or c_e I respectively.

    The electrical objective (``settings.objective: electrical``) is J = T + c_el E_el with
    E_el the electrical energy of the motor model ``motors`` [J] on the same midpoint grid
    (:func:`ecomotion.energy.electrical_energy`: sum_i h_i sum_j max(P_ij, eta_j P_ij),
    P = u qd + 3 R (u / (k_g k_t))^2) and c_el [s/J] the price of a joule in seconds.
    """

    c_e: float = 0.0
    Q: np.ndarray | None = None
    R: np.ndarray | None = None
    c_el: float = 0.0  # weight of the electrical energy [s/J]
    motors: Motors | None = None  # the motor model of E_el (needed when c_el > 0)

    def __post_init__(self):
        if self.c_el and self.motors is None:
            raise ValueError("Objective: c_el > 0 needs the motor model (motors)")
        if not self.c_el >= 0:
            raise ValueError(f"Objective.c_el: must be >= 0, got {self.c_el}")

    @classmethod
    def of(cls, kind: str, weight: float, motors=None) -> "Objective":
        """The objective of settings.objective ``kind`` at one weight of its sweep: T + c_e int u^T u dt
        ("paper") or T + c_el E_el with the robot's ``motors`` ("electrical")."""
        if kind == "electrical":
            return cls(c_el=float(weight), motors=motors)
        return cls(c_e=float(weight))

    def R_matrix(self, n: int) -> np.ndarray:
        return np.asarray(self.R, float) if self.R is not None else self.c_e * np.eye(n)

    @property
    def electrical(self) -> bool:
        """Whether J has an electrical-energy term (c_el > 0)."""
        return bool(self.c_el > 0)


@dataclass(frozen=True)
class MidpointTrajectory:
    """Midpoint-rule trajectory; see the module docstring for the layout."""

    h: np.ndarray  # (P,) interval duration per phase [s]
    N: int  # intervals per phase
    q: np.ndarray  # (P*N+1, n) [rad]
    qd: np.ndarray  # (P*N+1, n) [rad/s]
    qdd: np.ndarray  # (P*N, n) [rad/s^2]
    u: np.ndarray  # (P*N, n) [Nm]
    _t: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        h = np.atleast_1d(np.asarray(self.h, float))
        P = len(h)
        m = P * self.N
        for name, rows in (("q", m + 1), ("qd", m + 1), ("qdd", m), ("u", m)):
            arr = np.asarray(getattr(self, name), float)
            if arr.ndim != 2 or arr.shape[0] != rows:
                raise ValueError(f"MidpointTrajectory.{name}: expected {rows} rows, got shape {arr.shape}")
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        h.setflags(write=False)
        object.__setattr__(self, "h", h)
        t = np.concatenate([[0.0], np.cumsum(np.repeat(h, self.N))])
        t.setflags(write=False)
        object.__setattr__(self, "_t", t)

    @property
    def n_phases(self) -> int:
        return len(self.h)

    @property
    def n_joints(self) -> int:
        return self.q.shape[1]

    @property
    def interval_h(self) -> np.ndarray:
        """Duration of every interval, (P*N,) [s]."""
        return np.repeat(self.h, self.N)

    @property
    def phase_of_interval(self) -> np.ndarray:
        return np.repeat(np.arange(self.n_phases), self.N)

    @property
    def t(self) -> np.ndarray:
        """Node times, (P*N+1,) [s], starting at 0."""
        return self._t

    @property
    def duration(self) -> float:
        return float(self._t[-1])

    def midpoint_state(self) -> tuple[np.ndarray, np.ndarray]:
        return 0.5 * (self.q[:-1] + self.q[1:]), 0.5 * (self.qd[:-1] + self.qd[1:])

    def residuals(self) -> dict[str, float]:
        """Largest absolute residual of the two kinematic midpoint equations."""
        hh = self.interval_h[:, None]
        rq = self.q[1:] - self.q[:-1] - hh * 0.5 * (self.qd[1:] + self.qd[:-1])
        rv = self.qd[1:] - self.qd[:-1] - hh * self.qdd
        return {"q": float(np.abs(rq).max(initial=0.0)), "qd": float(np.abs(rv).max(initial=0.0))}

    def sample(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q, qd, qdd at arbitrary times in [0, duration] (constant acceleration per interval)."""
        times = np.clip(np.asarray(times, float), 0.0, self.duration)
        k = np.clip(np.searchsorted(self._t, times, side="right") - 1, 0, len(self.qdd) - 1)
        tau = (times - self._t[k])[:, None]
        a = self.qdd[k]
        qd = self.qd[k] + a * tau
        q = self.q[k] + self.qd[k] * tau + 0.5 * a * tau**2
        return q, qd, a

    def interval_extremes(self, k: int, tau0: float, tau1: float) -> tuple[np.ndarray, np.ndarray]:
        """Per-joint min and max of q over [tau0, tau1] inside interval k (local times)."""
        a, v, q0 = self.qdd[k], self.qd[k], self.q[k]

        def q_at(tt):
            return q0 + v * tt + 0.5 * a * tt * tt

        lo = np.minimum(q_at(tau0), q_at(tau1))
        hi = np.maximum(q_at(tau0), q_at(tau1))
        with np.errstate(divide="ignore", invalid="ignore"):
            tv = np.where(a != 0.0, -v / a, np.nan)
        inside = (tv > tau0) & (tv < tau1)
        if inside.any():
            qv = q_at(np.where(inside, tv, tau0))
            lo = np.where(inside, np.minimum(lo, qv), lo)
            hi = np.where(inside, np.maximum(hi, qv), hi)
        return lo, hi


@dataclass(frozen=True)
class Evaluation:
    """Measures of one trajectory, all computed by :func:`evaluate`."""

    travel_time_s: float
    energy_nm2s: float  # sum_i h_i u_i^T u_i, the paper's energy measure [N^2 m^2 s]
    objective: float  # duration + sum_i h_i L_i
    peak_velocity_ratio: float  # max |qd| / qd_max over nodes and joints
    peak_torque_ratio: float  # max |u| / u_max over midpoints and joints


def evaluate(
    traj: MidpointTrajectory,
    objective: Objective,
    qd_max: np.ndarray | None = None,
    u_max: np.ndarray | None = None,
) -> Evaluation:
    """Travel time, energy and objective of a trajectory on the midpoint grid."""
    hh = traj.interval_h
    energy = float(np.sum(hh * np.einsum("ij,ij->i", traj.u, traj.u)))
    n = traj.n_joints
    R = objective.R_matrix(n)
    L = np.einsum("ij,jk,ik->i", traj.u, R, traj.u)
    if objective.Q is not None:
        qm, vm = traj.midpoint_state()
        x = np.hstack([qm, vm])
        L = L + np.einsum("ij,jk,ik->i", x, np.asarray(objective.Q, float), x)
    J = traj.duration + float(np.sum(hh * L))
    if objective.electrical:
        _, vm = traj.midpoint_state()
        J += objective.c_el * float(np.sum(hh[:, None] * joint_power(objective.motors, vm, traj.u)))
    pv = float(np.max(np.abs(traj.qd) / qd_max)) if qd_max is not None else float("nan")
    pu = float(np.max(np.abs(traj.u) / u_max)) if u_max is not None else float("nan")
    return Evaluation(traj.duration, energy, J, pv, pu)
