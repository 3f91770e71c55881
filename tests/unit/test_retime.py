"""The one time-scaling formula (retime.py): samples, tightness both ways, the objective-optimal scale."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import ecomotion
from ecomotion.retime import (interval_samples, limit_scale, objective_scale, required_stretch, stretch_to_limits,
                              time_scale)
from ecomotion.timing import tune_velocity
from ecomotion.trajectory import Objective, evaluate

URDF = Path(ecomotion.__file__).resolve().parent / "robots" / "irb6640" / "irb6640.urdf"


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
