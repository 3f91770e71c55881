"""Uniform time scaling (ecomotion/acceptance/retime.py), the project's one time-stretch formula.

time_scale: t -> lambda t keeps the path and the midpoint equations, maps qd -> qd / lambda,
qdd -> qdd / lambda^2 and u -> g + (u - g) / lambda^2 (against pinocchio's RNEA).
required_stretch / limit_scale: the smallest lambda after which velocity and torque are within
their limits at every sample, tight in both directions; objective_scale minimises the objective.
"""

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import ecomotion
from ecomotion.acceptance.retime import (interval_samples, limit_scale, objective_scale, required_stretch,
                                         stretch_to_limits, time_scale)
from ecomotion.dynamics.objective import Objective, evaluate
from ecomotion.dynamics.trajectory import MidpointTrajectory
from ecomotion.timing import tune_velocity

DT = 1e-3  # required_stretch's default sampling step [s]


def midpoint_trajectory(model, q0, qd0, qdd, h, N):
    """Exact midpoint-rule trajectory from q0, qd0 with constant qdd per interval; u from RNEA."""
    steps = np.repeat(np.atleast_1d(h), N)
    q, qd = [np.asarray(q0, float)], [np.asarray(qd0, float)]
    for k, hk in enumerate(steps):
        q.append(q[-1] + hk * qd[-1] + 0.5 * hk * hk * qdd[k])
        qd.append(qd[-1] + hk * qdd[k])
    q, qd = np.array(q), np.array(qd)
    data = model.createData()
    qm, vm = 0.5 * (q[1:] + q[:-1]), 0.5 * (qd[1:] + qd[:-1])
    u = np.array([pin.rnea(model, data, qm[i], vm[i], qdd[i]) for i in range(len(qdd))])
    return MidpointTrajectory(np.atleast_1d(np.asarray(h, float)), N, q, qd, qdd, u)


@pytest.fixture(scope="module")
def robot(tiny_station):
    return tiny_station.robot


@pytest.fixture(scope="module")
def traj(robot, tiny_station):
    """Two phases (h = 0.05 s and 0.08 s, 6 intervals each), random accelerations and start velocity."""
    rng = np.random.default_rng(0)
    return midpoint_trajectory(robot.model, tiny_station.home, rng.uniform(-1, 1, 6), rng.uniform(-6, 6, (12, 6)),
                               np.array([0.05, 0.08]), 6)


def dense(model, traj, times):
    """qd and RNEA torques of ``traj`` at ``times`` [s]."""
    data = model.createData()
    q, qd, qdd = traj.sample(times)
    return qd, np.array([pin.rnea(model, data, q[k], qd[k], qdd[k]) for k in range(len(times))])


def grid(traj):
    """required_stretch's sample instants of ``traj``."""
    return np.append(np.arange(0.0, traj.duration, DT), traj.duration)


def worst_ratio_after(model, traj, lam, qd_max, u_max):
    """Largest velocity or torque ratio of time_scale(traj, lam) at the instants lam t of traj's samples."""
    qd, tau = dense(model, time_scale(model, traj, lam), lam * grid(traj))
    return max(float(np.max(np.abs(qd) / qd_max)), float(np.max(np.abs(tau) / u_max)))


@pytest.mark.parametrize("lam", [1.0, 1.37, 3.0])
def test_time_scale_keeps_the_path_and_the_midpoint_equations(robot, traj, lam):
    model = robot.model
    s = time_scale(model, traj, lam)
    assert np.array_equal(s.q, traj.q) and s.N == traj.N
    assert np.allclose(s.h, lam * traj.h, rtol=1e-15)
    assert max(s.residuals().values()) < 1e-12
    assert np.allclose(s.qd, traj.qd / lam, rtol=1e-14, atol=0) and np.allclose(s.qdd, traj.qdd / lam**2, rtol=1e-14, atol=0)
    # Between the nodes too: the scaled motion passes the same configurations lambda times later.
    t = np.linspace(0.0, traj.duration, 997)
    q0, qd0, _ = traj.sample(t)
    q1, qd1, _ = s.sample(lam * t)
    assert np.allclose(q1, q0, atol=1e-12) and np.allclose(qd1, qd0 / lam, atol=1e-12)


@pytest.mark.parametrize("lam", [1.0, 1.37, 3.0])
def test_time_scaled_torques_are_the_inverse_dynamics(robot, traj, lam):
    """u at the scaled midpoints equals pinocchio's RNEA there, and the closed form g + (u - g) / lambda^2."""
    model, data = robot.model, robot.model.createData()
    s = time_scale(model, traj, lam)
    qm, vm = s.midpoint_state()
    rnea = np.array([pin.rnea(model, data, qm[i], vm[i], s.qdd[i]) for i in range(len(qm))])
    assert np.allclose(s.u, rnea, rtol=0, atol=1e-8)
    g = np.array([pin.computeGeneralizedGravity(model, data, q) for q in qm])
    assert np.allclose(s.u, g + (traj.u - g) / lam**2, rtol=0, atol=1e-8)
    if lam > 1:
        assert not np.allclose(s.u, traj.u / lam**2, rtol=0, atol=1.0)  # gravity does not scale


def _assert_smallest(model, traj, lam, qd_max, u_max):
    assert worst_ratio_after(model, traj, lam, qd_max, u_max) <= 1 + 1e-9
    assert worst_ratio_after(model, traj, lam * (1 - 1e-6), qd_max, u_max) > 1


def test_required_stretch_for_a_velocity_limit(robot, traj):
    qd, _ = dense(robot.model, traj, grid(traj))
    qd_max = np.abs(qd).max(axis=0) / np.array([1.0, 1.3, 1.0, 1.1, 1.0, 1.0])  # joint 2 is 30 % too fast
    u_max = np.full(6, 1e9)
    lam = required_stretch(robot.model, traj, qd_max, u_max)
    assert lam == pytest.approx(1.3, rel=1e-8)
    _assert_smallest(robot.model, traj, lam, qd_max, u_max)


def test_required_stretch_for_torque_limits(robot, traj):
    """Every joint's torque 25 % beyond its limit somewhere, gravity within the limits everywhere."""
    model, data = robot.model, robot.model.createData()
    qd, tau = dense(model, traj, grid(traj))
    u_max = 0.8 * np.abs(tau).max(axis=0)
    q = traj.sample(grid(traj))[0]
    g = np.array([pin.computeGeneralizedGravity(model, data, qq) for qq in q])
    assert np.all(np.abs(g) < u_max)  # the case is what it claims
    qd_max = np.full(6, 1e3)
    lam = required_stretch(model, traj, qd_max, u_max)
    assert 1.05 < lam < 3
    _assert_smallest(model, traj, lam, qd_max, u_max)
    stretched, lam2 = stretch_to_limits(model, traj, qd_max, u_max)
    assert lam2 == lam and np.allclose(stretched.h, lam * traj.h, rtol=1e-15)


def test_required_stretch_is_one_when_nothing_is_exceeded(robot, traj):
    """1 up to the function's safety factor 1 + 1e-9 (it multiplies every answer by it), and no stretch."""
    qd, tau = dense(robot.model, traj, grid(traj))
    qd_max, u_max = 1.01 * np.abs(qd).max(axis=0), 1.01 * np.abs(tau).max(axis=0)
    assert 1.0 <= required_stretch(robot.model, traj, qd_max, u_max) <= 1.0 + 1e-9
    stretched, lam = stretch_to_limits(robot.model, traj, qd_max, u_max)
    assert stretched is traj and lam <= 1.0 + 1e-9


def test_required_stretch_is_infinite_when_gravity_alone_exceeds_a_limit(robot, tiny_station):
    """Holding still at home for 0.1 s with joint 3's limit at half its gravity torque: no slow-down helps."""
    model = robot.model
    hold = midpoint_trajectory(model, tiny_station.home, np.zeros(6), np.zeros((5, 6)), 0.02, 5)
    g = pin.computeGeneralizedGravity(model, model.createData(), tiny_station.home)
    u_max = robot.u_max.copy()
    u_max[2] = 0.5 * abs(g[2])
    assert required_stretch(model, hold, robot.qd_max, u_max) == np.inf
    stretched, lam = stretch_to_limits(model, hold, robot.qd_max, u_max)
    assert lam == np.inf and stretched is hold


def test_required_stretch_meets_a_limit_that_only_the_motion_keeps(robot, tiny_station):
    """The arm falls freely for 0.2 s (qdd = -M^-1 g: torques near zero) while joint 1 turns at 1 rad/s,
    25 % above its velocity limit. Joint 3's limit (300 Nm) is above its torque in this motion but below
    its gravity torque (1575 Nm): any slower fall needs more than 300 Nm, so no lambda >= 1.25 meets both
    limits and the answer is inf (it used to return 1.25, after which joint 3 needs 2 times its limit)."""
    model, data = robot.model, robot.model.createData()
    q0 = tiny_station.home
    a = -np.linalg.solve(pin.crba(model, data, q0), pin.computeGeneralizedGravity(model, data, q0))
    fall = midpoint_trajectory(model, q0, np.array([1.0, 0, 0, 0, 0, 0]), np.tile(a, (4, 1)), 0.05, 4)
    qd_max = robot.qd_max.copy()
    qd_max[0] = 0.8
    u_max = robot.u_max.copy()
    u_max[2] = 300.0
    _, tau = dense(model, fall, grid(fall))
    assert np.all(np.abs(tau) <= u_max)  # before stretching, only the velocity is beyond its limit
    lam = required_stretch(model, fall, qd_max, u_max)
    assert lam == np.inf or worst_ratio_after(model, fall, lam, qd_max, u_max) <= 1 + 1e-9
    assert lam == np.inf  # and here no lambda exists


URDF = Path(ecomotion.__file__).resolve().parent / "robot" / "robots" / "irb6640" / "irb6640.urdf"


@pytest.fixture(scope="module")
def case():
    model = pin.buildModelFromUrdf(str(URDF))
    path = np.array([[-2.0, -0.6, -1.5, -2.0, -1.0, -2.0], [2.0, 1.0, 0.5, 2.0, 1.0, 2.0]])
    traj = tune_velocity(model, path, model.velocityLimit, model.effortLimit, Objective()).trajectory
    return model, traj, np.asarray(model.velocityLimit, float), np.asarray(model.effortLimit, float)


def sampled_ratio(model, traj, qd_max, u_max, dt):
    """Worst velocity and torque ratio over interval_samples (RNEA) and the midpoint-rule u."""
    data = model.createData()
    q, qd, qdd = interval_samples(traj, dt)
    tau = np.array([pin.rnea(model, data, q[i], qd[i], qdd[i]) for i in range(len(q))])
    return max(float(np.max(np.abs(qd) / qd_max)), float(np.max(np.abs(tau) / u_max)),
               float(np.max(np.abs(traj.u) / u_max)))


def test_interval_samples_cover_both_ends_of_every_interval(case):
    _, traj, _, _ = case
    dt = 0.3 * float(traj.h[0])
    q, qd, qdd = interval_samples(traj, dt)
    per = int(np.ceil(traj.h[0] / dt)) + 1
    assert len(q) == traj.N * per
    for k in (0, 7, traj.N - 1):
        a, b = k * per, (k + 1) * per - 1
        np.testing.assert_allclose(q[a], traj.q[k], atol=1e-12)
        np.testing.assert_allclose(q[b], traj.q[k + 1], atol=1e-9)
        np.testing.assert_allclose(qd[b], traj.qd[k + 1], atol=1e-9)
        assert np.array_equal(qdd[a], traj.qdd[k]) and np.array_equal(qdd[b], traj.qdd[k])


@pytest.mark.parametrize("speed", [1.03, 0.9])
@pytest.mark.parametrize("velocity_limited", [True, False])
def test_limit_scale_is_tight_in_both_directions(case, speed, velocity_limited):
    """A too fast (1.03) or too slow (0.9) copy is scaled back to exactly the limits where it
    looks; with and without the velocity limit (then the torque, with gravity, decides)."""
    model, traj, qd_max, u_max = case
    if not velocity_limited:
        qd_max = np.full_like(qd_max, np.inf)
    moved = time_scale(model, traj, 1.0 / speed)
    dt = 0.5 * float(moved.h[0])
    lam = limit_scale(model, moved, qd_max, u_max, dt)
    assert (lam > 1.0) == (speed > 1.0)
    fixed = time_scale(model, moved, lam * (1 + 1e-12))
    assert sampled_ratio(model, fixed, qd_max, u_max, dt) <= 1 + 1e-9
    assert sampled_ratio(model, time_scale(model, moved, lam * (1 - 1e-6)), qd_max, u_max, dt) > 1.0
    if speed > 1.0:
        assert required_stretch(model, moved, qd_max, u_max, dt) == pytest.approx(lam, rel=1e-8)
        out, lam2 = stretch_to_limits(model, moved, qd_max, u_max, dt)
        assert lam2 > 1.0 and out.duration == pytest.approx(moved.duration * lam2, rel=1e-12)
    else:
        assert required_stretch(model, moved, qd_max, u_max, dt) == 1.0


def test_time_scale_keeps_the_dynamics_exact(case):
    model, traj, _, _ = case
    slow = time_scale(model, traj, 1.3)
    data = model.createData()
    qm, vm = slow.midpoint_state()
    u = np.array([pin.rnea(model, data, qm[i], vm[i], slow.qdd[i]) for i in range(len(qm))])
    np.testing.assert_allclose(slow.u, u, atol=1e-9 * np.abs(u).max())
    assert slow.residuals()["q"] < 1e-9 and slow.residuals()["qd"] < 1e-9


def test_objective_scale_minimises_the_objective(case):
    model, traj, _, _ = case
    for obj in (Objective(c_e=1e-8), Objective(c_e=1e-7)):
        lam = objective_scale(model, traj, obj)
        J = evaluate(time_scale(model, traj, lam), obj).objective
        for f in (0.99, 0.999, 1.001, 1.01):
            assert evaluate(time_scale(model, traj, lam * f), obj).objective > J
    assert objective_scale(model, traj, Objective(c_e=0.0)) == 0.0


FUNCTIONS = {  # smooth, flat, at a bound, kinked, stepped, and the shape of J(lambda) = lambda T + c / lambda
    "quadratic": (lambda x: (x - 1.3) ** 2, 0.5, 4.0, 1e-10 * 4.0),
    "cubic": (lambda x: (x - 2) * x * (x + 2) ** 2, -3.0, -1.0, 1e-5),
    "at the lower bound": (lambda x: x, 1.0, 4.0, 1e-10 * 4.0),
    "at the upper bound": (lambda x: -x, 1.0, 4.0, 1e-9),
    "kink": (lambda x: abs(x - 1.7), 1.0, 4.0, 1e-10 * 4.0),
    "flat": (lambda x: 1.0, 0.3, 4.0, 1e-6),
    "step": (lambda x: float(x > 2.2), 1.0, 4.0, 1e-10 * 4.0),
    "time and energy": (lambda x: 0.8 * x + 0.35 / x + 0.01 * np.cos(7 * x), 1.0, 4.0, 1e-10 * 4.0),
    "few iterations": (lambda x: np.sin(x), 0.0, 6.0, 1e-12),
}


@pytest.mark.parametrize("name", FUNCTIONS)
def test_the_bounded_minimum_is_scipys_float_for_float(name):
    """bounded_minimum is scipy's bounded Brent step for step: the same x, from the same evaluations."""
    from scipy.optimize import minimize_scalar

    from ecomotion.acceptance.retime import bounded_minimum

    f, a, b, xatol = FUNCTIONS[name]
    seen, theirs_seen = [], []
    ours = bounded_minimum(lambda x: seen.append(x) or f(x), a, b, xatol=xatol, maxiter=12 if "few" in name else 500)
    res = minimize_scalar(lambda x: theirs_seen.append(x) or f(x), bounds=(a, b), method="bounded",
                          options={"xatol": xatol, "maxiter": 12 if "few" in name else 500})
    assert ours == res.x and seen == theirs_seen and len(seen) == res.nfev
