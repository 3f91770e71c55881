"""A motion as piecewise constant acceleration in time: standing, joined, of a midpoint trajectory.

:class:`Motion` is the form every robot motion of a cycle takes once it is placed in time: a segment's
optimised or velocity-tuned trajectory (the midpoint rule reads q as quadratic between nodes), an
approach or depart move, a robot standing at a weld or in a wait. The cycle's timeline
(:mod:`ecomotion.export.timeline`), the coordination of a cell (:mod:`ecomotion.coordination`) and the
controller models of the robot programs (:mod:`ecomotion.export.controllers`) all use it. numpy only.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Motion:
    """q(t) on [0, duration]: interval k starts at ``t0[k]`` with ``q0[k]``, ``v0[k]`` and lasts ``h[k]`` at the
    constant acceleration ``a[k]`` (a midpoint trajectory's own form; a standing robot is one interval at rest)."""

    t0: np.ndarray  # (m,)
    h: np.ndarray  # (m,)
    q0: np.ndarray  # (m, n)
    v0: np.ndarray  # (m, n)
    a: np.ndarray  # (m, n)

    @property
    def duration(self) -> float:
        return float(self.t0[-1] + self.h[-1])

    @property
    def start(self) -> np.ndarray:
        return self.q0[0]

    @property
    def end(self) -> np.ndarray:
        return self.at(self.duration)

    def _k(self, t):
        return np.clip(np.searchsorted(self.t0, t, side="right") - 1, 0, len(self.h) - 1)

    def at(self, t: float) -> np.ndarray:
        k = int(self._k(t))
        tau = min(max(t - self.t0[k], 0.0), self.h[k])
        return self.q0[k] + self.v0[k] * tau + 0.5 * self.a[k] * tau * tau

    def sample(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """q and qd at many times."""
        times = np.asarray(times, float)
        k = self._k(times)
        tau = np.clip(times - self.t0[k], 0.0, self.h[k])[:, None]
        return self.q0[k] + self.v0[k] * tau + 0.5 * self.a[k] * tau ** 2, self.v0[k] + self.a[k] * tau

    def sample_all(self, times: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """q, qd and qdd at many times (qdd of the interval a time falls in; at a node, the later one's)."""
        times = np.asarray(times, float)
        q, qd = self.sample(times)
        return q, qd, self.a[self._k(times)]

    def speed(self, t0: float, t1: float) -> np.ndarray:
        """Per joint, the largest |qd| on [t0, t1] (qd is piecewise linear: the window's ends and the
        interval ends inside it)."""
        k0, k1 = int(self._k(t0)), int(self._k(t1))

        def v(k, t):
            return self.v0[k] + self.a[k] * min(max(t - self.t0[k], 0.0), self.h[k])

        out = np.maximum(np.abs(v(k0, t0)), np.abs(v(k1, t1)))
        if k1 > k0:
            ends = self.v0[k0:k1] + self.a[k0:k1] * self.h[k0:k1, None]
            out = np.maximum(out, np.abs(ends).max(axis=0))
            out = np.maximum(out, np.abs(self.v0[k0 + 1:k1 + 1]).max(axis=0))
        return out

    def travel(self, t0: float, t1: float) -> tuple[np.ndarray, np.ndarray]:
        """(q at the window's middle, per-joint bound of |q(t) - q(middle)| over the window)."""
        m = 0.5 * (t0 + t1)
        return self.at(m), self.speed(t0, t1) * (0.5 * (t1 - t0))


def standing(q: np.ndarray, duration: float) -> Motion:
    """A robot standing at q for ``duration`` seconds."""
    q = np.asarray(q, float)[None, :]
    z = np.zeros_like(q)
    return Motion(np.zeros(1), np.array([float(duration)]), q, z, z)


def of_trajectory(traj) -> Motion:
    """The motion of a :class:`~ecomotion.dynamics.trajectory.MidpointTrajectory` (q quadratic per interval)."""
    return Motion(np.asarray(traj.t[:-1], float), np.asarray(traj.interval_h, float), np.asarray(traj.q[:-1], float),
                  np.asarray(traj.qd[:-1], float), np.asarray(traj.qdd, float))


def joined(parts: list[Motion]) -> Motion:
    """The motions one after the other."""
    parts = [p for p in parts if p.duration > 0]
    offs = np.concatenate([[0.0], np.cumsum([p.duration for p in parts])])
    return Motion(np.concatenate([p.t0 + o for p, o in zip(parts, offs)]), np.concatenate([p.h for p in parts]),
                  np.vstack([p.q0 for p in parts]), np.vstack([p.v0 for p in parts]), np.vstack([p.a for p in parts]))
