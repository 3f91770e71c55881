"""The closed loop: a planned motion tracked by a sampled controller on a (perturbed) arm.

The controller runs at the period T (:data:`PERIOD_S`, 1 ms: industrial drives close their position
loops at 0.5-4 ms). At every instant t_k = k T it reads the state measured ``delay`` periods earlier,
compares it with the reference at that time and holds the feedback torque -K_k (x - x_r) for one
period (zero-order hold). The feedforward is the nominal inverse dynamics of the planned motion
evaluated continuously (as a drive interpolates its torque feedforward at its current-loop rate), so
with the nominal arm and no delay the tracked motion is the planned one up to the integration. The
torque (feedforward plus feedback) is clipped to the joints' limits u_max.

The arm is integrated by the classical Runge-Kutta method on a grid that holds every controller
instant and every node of the planned motion (within a step the reference is smooth and the
feedback constant), with steps of at most ``T / substeps``. After the planned motion the reference
holds its end for ``hold_s`` (:data:`HOLD_S`) so that the arm's settling at the end is measured too.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from ..dynamics.trajectory import MidpointTrajectory
from .lqr import GainSchedule
from .plant import Plant

PERIOD_S = 1.0e-3  #: the controller period T [s]
HOLD_S = 0.1  #: the end held after the planned motion [s]
SUBSTEPS = 2  #: integration steps per controller period at least
DIVERGED_RAD = 0.5  #: a joint error beyond this [rad] ends the simulation as diverged


@dataclass(frozen=True, eq=False)
class Reference:
    """The planned motion on the controller grid, with the nominal feedforward."""

    trajectory: MidpointTrajectory
    nominal: Plant
    period_s: float = PERIOD_S
    hold_s: float = HOLD_S

    @property
    def steps(self) -> int:
        """K: the controller instants are t_0 .. t_K."""
        return int(np.ceil((self.trajectory.duration + self.hold_s) / self.period_s - 1e-9))

    @property
    def times(self) -> np.ndarray:
        return np.arange(self.steps + 1) * self.period_s

    def sample(self, t) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q_r, qd_r, qdd_r at times t (the end at rest after the motion), (len(t), n)."""
        t = np.atleast_1d(np.asarray(t, float))
        q, qd, qdd = self.trajectory.sample(t)
        after = t >= self.trajectory.duration
        q[after] = self.trajectory.q[-1]
        qd[after] = 0.0
        qdd[after] = 0.0
        return q, qd, qdd

    def state(self, t: float, t_mid: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q_r, qd_r, qdd_r at one time t, on the interval that holds ``t_mid`` (an integration step's
        middle: at a node the step's own interval, not the next one)."""
        traj = self.trajectory
        if t_mid >= traj.duration:
            return traj.q[-1], np.zeros(traj.n_joints), np.zeros(traj.n_joints)
        k = min(int(np.searchsorted(traj.t, t_mid, side="right")) - 1, len(traj.qdd) - 1)
        tau = t - traj.t[k]
        a = traj.qdd[k]
        return traj.q[k] + traj.qd[k] * tau + 0.5 * a * tau * tau, traj.qd[k] + a * tau, a

    def feedforward(self, q, qd, qdd) -> np.ndarray:
        return self.nominal.inverse(q, qd, qdd)

    def grid(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """(q_r, qd_r, tau_ff) on the controller instants, and the times."""
        t = self.times
        q, qd, qdd = self.sample(t)
        return q, qd, np.array([self.feedforward(*x) for x in zip(q, qd, qdd)]), t


@dataclass(frozen=True)
class Tracked:
    """One closed-loop simulation, sampled at the controller instants."""

    times: np.ndarray  # (K + 1,) [s]
    q: np.ndarray  # (K + 1, n) [rad]
    qd: np.ndarray  # (K + 1, n) [rad/s]
    q_ref: np.ndarray
    qd_ref: np.ndarray
    saturated: int  # controller periods in which a joint's torque was clipped to u_max
    diverged: bool  # a joint error grew beyond DIVERGED_RAD (the samples end there)


def _integration_grid(t0: float, t1: float, nodes: np.ndarray, dt_max: float) -> np.ndarray:
    """The step ends in (t0, t1]: every node inside, and at most dt_max between consecutive ones."""
    cuts = np.concatenate([[t0], nodes[(nodes > t0 + 1e-12) & (nodes < t1 - 1e-12)], [t1]])
    out = []
    for a, b in zip(cuts[:-1], cuts[1:]):
        m = max(1, int(np.ceil((b - a) / dt_max - 1e-9)))
        out.extend(a + (b - a) * np.arange(1, m + 1) / m)
    return np.array(out)


@dataclass(frozen=True)
class Steps:
    """The integration steps of a reference, per controller period: each step's length and the feedforward
    at its start, middle and end (the same for every arm and controller: computed once)."""

    period: list  # per controller period k: (h (m,), tau_ff (m, 3, n): at t, t + h/2, t + h)


def integration_steps(ref: Reference, substeps: int = SUBSTEPS) -> Steps:
    """The Runge-Kutta steps of every controller period with the nominal feedforward at their stages."""
    nodes = np.asarray(ref.trajectory.t, float)
    times = ref.times
    out = []
    for k in range(len(times) - 1):
        ends = _integration_grid(times[k], times[k + 1], nodes, ref.period_s / substeps)
        starts = np.concatenate([[times[k]], ends[:-1]])
        ff = np.empty((len(ends), 3, ref.trajectory.n_joints))
        for i, (a, b) in enumerate(zip(starts, ends)):
            m = 0.5 * (a + b)
            for j, t in enumerate((a, m, b)):
                ff[i, j] = ref.feedforward(*ref.state(t, m))
        out.append((ends - starts, ff))
    return Steps(out)


def simulate(ref: Reference, arm: Plant, schedule: GainSchedule, u_max: np.ndarray, delay: int = 0,
             steps: Steps | None = None) -> Tracked:
    """Track ``ref`` with the feedback ``schedule`` on ``arm`` (the true dynamics), ``delay`` periods late;
    ``steps``: :func:`integration_steps` of ``ref`` (made here if not given)."""
    T = ref.period_s
    if abs(schedule.period_s - T) > 1e-12 or len(schedule.gains) != ref.steps + 1:
        raise ValueError("simulate: the gain schedule is not on the reference's controller grid")
    steps = integration_steps(ref) if steps is None else steps
    n = arm.n
    times = ref.times
    q_ref, qd_ref, _ = ref.sample(times)
    x_ref = np.hstack([q_ref, qd_ref])
    u_max = np.asarray(u_max, float)
    q, v = ref.trajectory.q[0].copy(), ref.trajectory.qd[0].copy()
    X = np.empty((len(times), 2 * n))
    X[0, :n], X[0, n:] = q, v
    saturated, diverged, last = 0, False, len(times) - 1
    model, data, aba = arm.model, arm.data, pin.aba
    Fv, Fc, ieps, lo = arm.viscous, arm.coulomb, 1.0 / arm.eps, -u_max

    def acc(q, v, tau):
        """qdd under the (already clipped) torque, the friction inline: this is the inner loop."""
        return aba(model, data, q, v, tau - Fv * v - Fc * np.tanh(v * ieps))

    for k, (hs, ffs) in enumerate(steps.period):
        j = max(k - delay, 0)
        u_fb = -schedule.gains[k] @ (X[j] - x_ref[j])
        # the torques of every stage of the period at once (the feedback is held over the period): clipped to
        # the drives' limits, the period saturated if any was
        taus = ffs + u_fb
        clipped = np.minimum(np.maximum(taus, lo), u_max)
        saturated += bool((clipped != taus).any())
        for h, tau in zip(hs, clipped):
            h2 = 0.5 * h
            a1 = acc(q, v, tau[0])
            v2 = v + h2 * a1
            a2 = acc(q + h2 * v, v2, tau[1])
            v3 = v + h2 * a2
            a3 = acc(q + h2 * v2, v3, tau[1])
            v4 = v + h * a3
            a4 = acc(q + h * v3, v4, tau[2])
            q = q + (h / 6.0) * (v + 2.0 * (v2 + v3) + v4)
            v = v + (h / 6.0) * (a1 + 2.0 * (a2 + a3) + a4)
        X[k + 1, :n], X[k + 1, n:] = q, v
        if not (np.all(np.isfinite(q)) and np.all(np.isfinite(v))) or np.abs(q - q_ref[k + 1]).max() > DIVERGED_RAD:
            diverged, last = True, k + 1
            break
    X = X[:last + 1]
    return Tracked(times[:last + 1], X[:, :n], X[:, n:], q_ref[:last + 1], qd_ref[:last + 1], saturated, diverged)
