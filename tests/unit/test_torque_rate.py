"""The torque-rate limit (issue 25): the gearbox torque profile, its limit in steps (ii) and (iii), the
verdict and the time stretch, and what the drive model and the limit change on the paper's two-joint case."""

from dataclasses import replace

import numpy as np
import pinocchio as pin
import pytest

from ecomotion.acceptance import judge
from ecomotion.acceptance.retime import rate_scale, stretch_to_limits, time_scale
from ecomotion.dynamics import torque_rate
from ecomotion.dynamics.friction import exact_torques, rnea_rows
from ecomotion.dynamics.objective import Objective, evaluate
from ecomotion.ocp import OcpSettings, cached_solver, optimize
from ecomotion.ocp.trust_region import problem_for, solver_options
from ecomotion.timing import TimingSettings, tune_velocity

# the paper's two-joint case: start, a via point beside the wall, end (as in test_trust_region)
TWO_DOF_PATH = np.array([[0.59341195, -0.2443461], [0.03509468, 0.00782926], [-0.06981317, 0.52359878]])
N = 20


def tuned(robot, c_e=0.0, path=TWO_DOF_PATH):
    return tune_velocity(robot.model, path, robot.qd_max, robot.u_max, Objective(c_e=c_e), TimingSettings(N=N),
                         friction=robot.friction, rate=robot.torque_rate).trajectory


def test_the_profile_runs_through_the_holds_and_the_interval_torques(two_dof_default):
    """Holds at the start, at the resting knot (a vertex of the tuned path) and at the end; every interval's
    link-side torque (u without the rotor inertia and friction) at its midpoint time; slopes between."""
    r = two_dof_default.robot
    tr = tuned(r)
    t, tau = torque_rate.profile(r.model, tr, r.friction)
    assert len(t) == len(tr.qdd) + 3 and np.all(np.diff(t) > 0)  # two phases: one resting knot
    g = torque_rate.gravity_rows(r.model, tr.q[[0, tr.N, -1]])
    np.testing.assert_allclose(tau[[0, N + 1, -1]], g, atol=1e-9)
    qm, vm = tr.midpoint_state()
    rigid = pin.Model(r.model)
    rigid.armature = np.zeros(rigid.nv)
    np.testing.assert_allclose(tau[1:N + 1], rnea_rows(rigid, rigid.createData(), qm[:N], vm[:N], tr.qdd[:N]),
                               atol=1e-6 * r.u_max.max())
    np.testing.assert_allclose(t[1], 0.5 * tr.h[0])
    s = torque_rate.slopes(t, tau)
    np.testing.assert_allclose(s[3], (tau[4] - tau[3]) / (t[4] - t[3]))


def test_velocity_tuning_keeps_the_rate_and_the_unlimited_motion_breaks_it(two_dof_default):
    """Step (ii) with the limit: the rate holds at every piece of the profile (the verdict agrees); the same
    path tuned without it steps from the hold to full torque in half an interval, and is faster."""
    r = two_dof_default.robot
    limited = tuned(r)
    free = tuned(replace(r, torque_rate=None))
    assert torque_rate.rate_ratio(r.model, limited, r.torque_rate, r.friction)["rate_ratio"] <= 1 + 1e-6
    assert torque_rate.rate_ratio(r.model, free, r.torque_rate, r.friction)["rate_ratio"] > 2.0
    assert limited.duration > 1.05 * free.duration
    v = judge(r, limited)
    assert v.ok and v.checks["rate_ratio"] <= 1 + 1e-6, v.reason


def test_the_verdict_refuses_a_torque_that_changes_too_fast(two_dof_default):
    """A motion planned without the limit is refused by the verdict of a robot that has one, naming the joint;
    the smallest uniform slow-down that meets the limit makes it acceptable (the safety net of step iii)."""
    r = two_dof_default.robot
    free = tuned(replace(r, torque_rate=None))
    v = judge(r, free)
    assert not v.ok and "torque rate of joint_" in v.reason and v.checks["rate_ratio"] > 2.0
    slow, lam = stretch_to_limits(r.model, free, r.qd_max, r.u_max, friction=r.friction, rate=r.torque_rate)
    assert lam > 1.0 and judge(r, slow).ok
    assert torque_rate.rate_ratio(r.model, slow, r.torque_rate, r.friction)["rate_ratio"] == pytest.approx(1.0, abs=1e-6)


def test_the_rate_stretch_is_the_smallest_scale(two_dof_default):
    """rate_scale equals a scan over uniform time scales: the limit holds at it and beyond, not 0.2 % below."""
    r = two_dof_default.robot
    free = tuned(replace(r, torque_rate=None))
    lam = rate_scale(r.model, free, r.torque_rate, r.friction)

    def ratio(x):
        return torque_rate.rate_ratio(r.model, time_scale(r.model, free, x, r.friction), r.torque_rate,
                                      r.friction)["rate_ratio"]

    assert ratio(lam) <= 1 + 1e-9 and ratio(0.998 * lam) > 1.0
    assert all(ratio(x) <= 1.0 + 1e-9 for x in lam * np.array([1.01, 1.3, 2.0, 5.0]))


@pytest.mark.slow
def test_drives_and_rate_on_and_off_on_the_two_joint_case(two_dof_station, two_dof_default, tmp_path):
    """What docs/drives.md documents ("The torque-rate limit"), on the paper's Fig. 3 case (time-optimal, c_e = 0):

    * the paper's motion is not one the robot with its drives can follow: with the rotor inertia in, it needs
      more than its torque limits;
    * the drive model alone (no rate limit) slows the time-optimal motion, and its torque switches faster
      than the limit allows;
    * the rate limit slows it further and holds, in step (ii) and in step (iii), which still gains.
    """
    paper, default = two_dof_station.robot, two_dof_default.robot
    drives = replace(default, torque_rate=None)
    t_paper, t_drives, t_rate = (tuned(x) for x in (paper, drives, default))
    assert t_paper.duration < t_drives.duration < t_rate.duration
    # the paper's motion under the drive model's dynamics
    qm, vm = t_paper.midpoint_state()
    u = rnea_rows(default.model, default.model.createData(), qm, vm, t_paper.qdd, default.friction)
    assert np.max(np.abs(u) / default.u_max) > 1.2
    assert torque_rate.rate_ratio(default.model, t_drives, default.torque_rate, default.friction)["rate_ratio"] > 2.0
    # step (iii) with the default dynamics: converged, the rate held, faster than its start
    cm, obj, s = two_dof_default.collision_model(), Objective(), OcpSettings()
    solver = cached_solver(default.model, problem_for(default, t_rate.n_phases, N, s, obj), cache_dir=tmp_path,
                           method=s.method, options=solver_options(s))
    res = optimize(solver, cm, t_rate, obj, s)
    assert res.status == "converged", res.reason
    exact = exact_torques(default.model, res.trajectory, default.friction)  # the NLP's Coulomb term is smooth
    out, lam = stretch_to_limits(default.model, exact, default.qd_max, default.u_max,
                                 friction=default.friction, rate=default.torque_rate)
    v = judge(default, out, cm)
    assert v.ok, v.reason
    assert lam < 1.001 and v.checks["rate_ratio"] <= 1.001
    assert evaluate(out, obj).objective < 0.9 * evaluate(t_rate, obj).objective
