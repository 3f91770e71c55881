"""What a robot controller executes of a program: servoj setpoints, MoveAbsJ moves, trajectory splines.

Each model rebuilds, from what a program says (as the format's reader reads it back), the joint motion
that the controller executes under its documented interpolation: an object with ``duration``, the
``knots`` (the times the program fixes) and ``sample(times) -> (q, qd, qdd)`` [rad, rad/s, rad/s^2].

* :class:`ServoStream`, URScript ``servoj(q, t=...)``: "time where the command is controlling the
  robot; the function is blocking for time t" (UR script manual), one setpoint per controller period.
  The motion is the setpoints at their times (the robot at setpoint i when its i-th period ends),
  straight in joint space between them; its velocity is each period's mean velocity at the period's
  middle, linear between (its acceleration the slope of that). ``lookahead_time`` and ``gain`` (the servo's smoothing, which adds a lag
  of about the lookahead time) are not modelled.
* :class:`BlendedMoves`, RAPID ``MoveAbsJ ... \\T:=T`` (a joint move that takes T seconds; all axes
  reach the target together, ABB's joint interpolation): linear segments with parabolic blends through
  via points (Craig, *Introduction to Robotics*, sec. 7.3). Between two fine points the motion runs on
  the straight joint-space lines through consecutive targets at their times; at each fly-by target the
  velocity change is blended at constant acceleration over tau_k = min(T_k, T_k+1), centred on the
  target (the corner path reaches from the middle of one move to the middle of the next, as a zone
  does that the controller has cut to half the distance to the closest target, ABB's zonedata rule;
  the target itself is passed at (v_k+1 - v_k) tau_k / 8 from it). From and to the fine points (rest)
  the first and last half moves are a blend from and to rest, with the first and last lines steepened
  so that the moves keep their times (Craig's end segments). One move between two fine points is a
  triangular velocity profile.
* :class:`JointTrajectory`, ros2_control's joint_trajectory_controller (``interpolation_method``
  splines): between two consecutive points a linear, cubic or quintic polynomial when both points
  carry positions, positions and velocities, or all three (its trajectory.cpp decides per interval);
  before the first point the robot stands at it, after the last it holds the last.

numpy only: no robot, no program text (the readers are the format modules').
"""

from __future__ import annotations

import numpy as np

from ..dynamics.motion import Motion


class ServoStream:
    """The motion of a stream of servoj setpoints: the robot starts at ``start`` at time 0 and is at
    ``setpoints[i]`` when its period ``periods[i]`` [s] ends (module docstring). Its velocity is the mean
    velocity of each period at the period's middle, linear between, zero before the stream and after it
    (the robot stands); its acceleration the slope of that (what the servo needs to pass the setpoints)."""

    def __init__(self, start, setpoints, periods):
        q = np.vstack([np.asarray(start, float)[None, :], np.asarray(setpoints, float).reshape(-1, len(start))])
        dt = np.asarray(periods, float).reshape(-1)
        if len(dt) != len(q) - 1 or np.any(dt <= 0):
            raise ValueError(f"servo stream: {len(q) - 1} setpoints need as many positive periods, got {len(dt)}")
        self.knots = np.concatenate([[0.0], np.cumsum(dt)])
        self.q = q
        zero = np.zeros((1, q.shape[1]))
        self._tv = np.concatenate([[0.0], 0.5 * (self.knots[:-1] + self.knots[1:]), [self.knots[-1]]])
        self._v = np.vstack([zero, np.diff(q, axis=0) / dt[:, None], zero])
        self._a = np.diff(self._v, axis=0) / np.diff(self._tv)[:, None]

    @property
    def duration(self) -> float:
        return float(self.knots[-1])

    def sample(self, times):
        times = np.clip(np.asarray(times, float), 0.0, self.duration)
        k = np.clip(np.searchsorted(self.knots, times, side="right") - 1, 0, len(self.knots) - 2)
        s = ((times - self.knots[k]) / (self.knots[k + 1] - self.knots[k]))[:, None]
        q = self.q[k] + s * (self.q[k + 1] - self.q[k])
        j = np.clip(np.searchsorted(self._tv, times, side="right") - 1, 0, len(self._a) - 1)
        qd = self._v[j] + self._a[j] * (times - self._tv[j])[:, None]
        return q, qd, self._a[j]


def _run(P: np.ndarray, T: np.ndarray) -> list[tuple[float, np.ndarray]]:
    """The (duration, acceleration) pieces of one run of moves between two fine points: targets P
    (M + 1, n), move times T (M,), from rest at P[0] to rest at P[-1] (module docstring)."""
    M = len(T)
    if M == 1:
        a = 4.0 * (P[1] - P[0]) / T[0] ** 2
        return [(0.5 * T[0], a), (0.5 * T[0], -a)]
    tau = np.concatenate([[0.5 * T[0]], np.minimum(T[:-1], T[1:]), [0.5 * T[-1]]])  # blend k at target k
    v = np.diff(P, axis=0) / T[:, None]
    v[0] = (P[1] - P[0]) / (T[0] - 0.5 * tau[0])
    v[-1] = (P[-1] - P[-2]) / (T[-1] - 0.5 * tau[-1])
    zero = np.zeros(P.shape[1])
    out = [(tau[0], v[0] / tau[0])]
    for k in range(1, M + 1):  # line k (its velocity v[k-1]) and the blend at target k
        start = tau[0] if k == 1 else 0.5 * tau[k - 1]
        end = tau[k] if k == M else 0.5 * tau[k]
        line = T[k - 1] - start - end
        if line > 1e-12 * T[k - 1]:
            out.append((line, zero))
        if k < M:
            out.append((tau[k], (v[k] - v[k - 1]) / tau[k]))
    out.append((tau[-1], -v[-1] / tau[-1]))
    return out


class BlendedMoves:
    """The motion of a RAPID program's moves: ``steps`` in order, each ("move", target, T, fine) or
    ("wait", seconds), from rest at ``start``; a run of fly-by moves ends at the next fine move."""

    def __init__(self, start, steps):
        q = np.asarray(start, float)
        n = len(q)
        pieces: list[tuple[float, np.ndarray]] = []  # (duration, acceleration); velocity and position integrate
        self.knots = [0.0]
        run_P, run_T = [q], []
        t = 0.0
        for st in steps:
            if st[0] == "wait":
                if run_T:
                    raise ValueError("RAPID replay: a WaitTime inside a run of fly-by moves (the last move "
                                     "before it is not a fine point)")
                pieces.append((float(st[1]), np.zeros(n)))
                t += float(st[1])
                self.knots.append(t)
                continue
            _, target, T, fine = st
            if not T > 0:
                raise ValueError(f"RAPID replay: a move of {T} s (\\T must be positive)")
            run_P.append(np.asarray(target, float))
            run_T.append(float(T))
            t += float(T)
            self.knots.append(t)
            if fine:
                pieces += _run(np.array(run_P), np.array(run_T))
                run_P, run_T = [run_P[-1]], []
        if run_T:
            raise ValueError("RAPID replay: the program ends on a fly-by move (the last move must be a fine point)")
        self.knots = np.array(self.knots)
        h = np.array([p[0] for p in pieces]) if pieces else np.zeros(1)
        a = np.array([p[1] for p in pieces]).reshape(-1, n) if pieces else np.zeros((1, n))
        t0 = np.concatenate([[0.0], np.cumsum(h)[:-1]])
        q0, v0 = np.empty_like(a), np.empty_like(a)
        qc, vc = q.copy(), np.zeros(n)
        for k in range(len(h)):
            q0[k], v0[k] = qc, vc
            qc = qc + vc * h[k] + 0.5 * a[k] * h[k] ** 2
            vc = vc + a[k] * h[k]
        self.motion = Motion(t0, h, q0, v0, a)
        self.end = qc
        self.end_velocity = vc

    @property
    def duration(self) -> float:
        return float(self.knots[-1])

    def sample(self, times):
        return self.motion.sample_all(np.clip(np.asarray(times, float), 0.0, self.duration))


def _coefficients(T, p0, p1, v0=None, v1=None, a0=None, a1=None) -> np.ndarray:
    """(6, n) polynomial coefficients c_0 .. c_5 of the joint trajectory controller's segment."""
    c = np.zeros((6, len(p0)))
    c[0] = p0
    if v0 is None or v1 is None:
        c[1] = (p1 - p0) / T
    elif a0 is None or a1 is None:
        c[1] = v0
        c[2] = (-3 * p0 + 3 * p1 - 2 * v0 * T - v1 * T) / T ** 2
        c[3] = (2 * p0 - 2 * p1 + v0 * T + v1 * T) / T ** 3
    else:
        T2 = T * T
        c[1], c[2] = v0, 0.5 * a0
        c[3] = (-20 * p0 + 20 * p1 - 3 * a0 * T2 + a1 * T2 - 12 * v0 * T - 8 * v1 * T) / (2 * T ** 3)
        c[4] = (30 * p0 - 30 * p1 + 3 * a0 * T2 - 2 * a1 * T2 + 16 * v0 * T + 14 * v1 * T) / (2 * T ** 4)
        c[5] = (-12 * p0 + 12 * p1 - a0 * T2 + a1 * T2 - 6 * v0 * T - 6 * v1 * T) / (2 * T ** 5)
    return c


class JointTrajectory:
    """The motion of a JointTrajectory message as the joint trajectory controller samples it: ``times``
    (time_from_start [s], increasing), ``positions`` (m, n), ``velocities`` and ``accelerations`` (m, n)
    or None (the message leaves them empty; a row of NaN: that point does)."""

    def __init__(self, times, positions, velocities=None, accelerations=None):
        t = np.asarray(times, float)
        p = np.asarray(positions, float)
        if np.any(np.diff(t) <= 0):
            raise ValueError("joint trajectory: time_from_start must increase from point to point")
        v = None if velocities is None else np.asarray(velocities, float)
        a = None if accelerations is None else np.asarray(accelerations, float)
        self.knots = t
        self.degree = 1 if v is None else (3 if a is None else 5)

        def row(x, k):
            return None if x is None or np.isnan(x[k]).any() else x[k]

        self.coef = np.array([_coefficients(t[k + 1] - t[k], p[k], p[k + 1], row(v, k), row(v, k + 1),
                                            row(a, k), row(a, k + 1))
                              for k in range(len(t) - 1)]) if len(t) > 1 else np.zeros((0, 6, p.shape[1]))
        self.first, self.last = p[0], p[-1]

    @property
    def duration(self) -> float:
        return float(self.knots[-1])

    def sample(self, times):
        times = np.asarray(times, float)
        n = len(self.first)
        q, qd, qdd = (np.zeros((len(times), n)) for _ in range(3))
        q[:] = self.first
        if not len(self.coef):
            return q, qd, qdd
        k = np.clip(np.searchsorted(self.knots, times, side="right") - 1, 0, len(self.coef) - 1)
        tau = np.clip(times - self.knots[k], 0.0, self.knots[k + 1] - self.knots[k])[:, None]
        c = self.coef[k]  # (s, 6, n)
        powers = tau[:, :, None] ** np.arange(6)[None, None, :]  # (s, 1, 6)
        q = np.einsum("sip,spn->sn", powers, c)
        d1 = np.arange(1, 6)
        qd = np.einsum("sip,spn->sn", powers[:, :, :5] * d1, c[:, 1:])
        d2 = np.arange(2, 6) * np.arange(1, 5)
        qdd = np.einsum("sip,spn->sn", powers[:, :, :4] * d2, c[:, 2:])
        before, after = times < self.knots[0], times > self.knots[-1]
        q[before], q[after] = self.first, self.last
        qd[before | after], qdd[before | after] = 0.0, 0.0
        return q, qd, qdd
