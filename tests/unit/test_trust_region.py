"""Step (iii)'s trust-region iteration: linearised clearance rows, step box, certificate, convergence.

On the paper's two-joint case (two_dof: a wall across the straight line) with a short grid,
and on the tiny 6-DOF station for the wrist.
"""

from pathlib import Path

import numpy as np
import pytest

from conftest import PAPER
from dense_clearance import dense_trajectory_clearance
from ecomotion.acceptance.measure import dense_limit_ratios
from ecomotion.dynamics import wrist
from ecomotion.dynamics.objective import Objective, evaluate
from ecomotion.geometry.certificate import certify_trajectory
from ecomotion.geometry.linearize import PairFinder
from ecomotion.ocp import OcpSettings, cached_solver, optimize
from ecomotion.ocp.trust_region import _Linearisation, problem_for, regularized, solver_options
from ecomotion.planning import plan_segment
from ecomotion.station.station import segments
from ecomotion.timing import TimingSettings, tune_velocity

N = 10


_PATHS = {}  # OMPL is seeded once per process: plan each segment once, so every test starts alike

# The two_dof path as RRTConnect plans it in a fresh process (start, a via point beside the wall, end).
# OMPL's random stream depends on what ran before in the same process, so the tests on two_dof start
# from this fixed path, certified collision free below, not from whatever the planner returns here.
TWO_DOF_PATH = np.array([[0.59341195, -0.2443461], [0.03509468, 0.00782926], [-0.06981317, 0.52359878]])


def setup(st, k, c_e, cache, settings=OcpSettings(), n_nodes=N):
    cm, r = st.collision_model(), st.robot
    if (st.name, k) not in _PATHS:
        sg = segments(st)[k]
        if (st.name, k) == ("two_dof", 0):
            assert np.allclose(TWO_DOF_PATH[[0, -1]], [sg.q_start, sg.q_end], atol=1e-7)
            assert cm.certify_path(TWO_DOF_PATH)[0]
            _PATHS[(st.name, k)] = TWO_DOF_PATH
        else:
            _PATHS[(st.name, k)] = plan_segment(cm, sg.q_start, sg.q_end, st.settings.planner).vertices
    path = _PATHS[(st.name, k)]
    obj = Objective(c_e=c_e)
    start = tune_velocity(r.model, path, r.qd_max, r.u_max, obj, TimingSettings(N=n_nodes)).trajectory
    solver = cached_solver(r.model, problem_for(r, start.n_phases, n_nodes, settings), cache_dir=cache,
                           method=settings.method, options=solver_options(settings))
    return cm, r, path, start, solver, obj


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    return tmp_path_factory.mktemp("cache")


@pytest.fixture(scope="module")
def case(two_dof_station, cache):
    return (two_dof_station,) + setup(two_dof_station, 0, 0.0, cache)


@pytest.fixture(scope="module")
def result(case):
    st, cm, r, _, start, solver, obj = case
    return optimize(solver, cm, start, obj, OcpSettings())


def test_a_step_keeps_the_linearised_rows_and_the_box(case):
    """One subproblem around the velocity-tuned start: every linearised pair row and the step box hold at
    its solution, and some row binds (the wall is close), so the rows are what shaped the step."""
    st, cm, r, _, start, solver, obj = case
    s = OcpSettings()
    margin = np.full(len(start.q), s.margin_m)
    lin = _Linearisation(PairFinder(cm), start, s, margin, [set() for _ in start.q])
    radius = np.full(len(start.q), 0.5)
    lb, ub = lin.box(radius)
    reg_obj, reg_kw = regularized(obj, solver.problem, s)
    sol = solver.solve(start, lb, ub, reg_obj, collision_rows=lin.A, collision_lb=lin.b, **reg_kw)
    assert sol.converged
    q = sol.trajectory.q
    slack = np.einsum("ikn,in->ik", lin.A, q) - lin.b
    rows = np.isfinite(lin.b)
    assert rows.sum() > 0 and slack[rows].min() > -1e-8
    assert slack[rows].min() < 1e-6  # a row is active
    assert np.all(q >= lb - 1e-9) and np.all(q <= ub + 1e-9)
    # each row is the pair distance's first-order model: exact at q^k, its gradient by finite differences
    i, k = np.argwhere(rows)[0]
    pr = lin.pairs[i]
    dq = np.random.default_rng(0).normal(size=r.nq) * 1e-5
    nm = pr.names[k]
    d = {}
    for sgn in (1, -1):
        again = PairFinder(cm).nearest(start.q[i] + sgn * dq, 1.0, 50, include=[nm])
        d[sgn] = again.d[list(again.names).index(nm)]
    assert (d[1] - d[-1]) / 2 == pytest.approx(pr.a[k] @ dq, rel=1e-3, abs=1e-9)


def test_converges_certified_and_verified(case, result, cache):
    st, cm, r, _, start, _, obj = case
    res = result
    assert res.status == "converged", res.reason
    last = res.log[-1]
    s = OcpSettings()
    assert last.accepted and last.box_active == 0
    assert last.solved_change < s.rel_tol or last.step_rad < s.step_tol  # the rule the reason names
    assert abs(last.objective_change) < 10 * s.rel_tol  # the user's J has settled too
    assert res.iterations == sum(x.accepted for x in res.log) and res.rejected == sum(not x.accepted for x in res.log)
    J0, J1 = evaluate(start, obj).objective, evaluate(res.trajectory, obj).objective
    assert J1 < 0.85 * J0  # no stop at the via points any more
    assert certify_trajectory(cm, res.trajectory).ok
    dense = dense_trajectory_clearance(cm, res.trajectory, step_m=1e-3)
    assert dense.min_clearance_m >= cm.d_c - 1e-3  # independent of the certificate's bound (1 mm sample spacing)
    d = dense_limit_ratios(r.model, res.trajectory, r.qd_max, r.u_max)
    assert d["grid_torque_ratio"] <= 1 + 1e-6 and d["grid_velocity_ratio"] <= 1 + 1e-6
    assert d["torque_ratio"] <= 1.001  # the interval ends are limited too
    assert max(d["residual_q"], d["residual_qd"]) < 1e-8
    np.testing.assert_allclose(res.trajectory.q[[0, -1]], start.q[[0, -1]])
    assert np.abs(res.trajectory.qd[[0, -1]]).max() < 1e-9
    # the regularisation moves J by less than 0.5 %: J alone's nearest optimum, from the result
    plain = OcpSettings(regularization=0.0, velocity_regularization=0.0, acceleration_regularization=0.0)
    ps = cached_solver(r.model, problem_for(r, start.n_phases, N, plain), cache_dir=cache, options=solver_options(plain))
    polished = optimize(ps, cm, res.trajectory, obj, plain)
    assert polished.objective <= res.objective * (1 + 1e-9)
    assert res.objective <= polished.objective * 1.005
    assert res.regularization_share > 0


def test_reaches_what_a_long_run_of_the_papers_sensitivity_constraint_reaches(two_dof_station, cache, result):
    """The paper's 1-norm sensitivity ball, run with ten times the budget and a tight tolerance, ends no better
    than 0.5 % below the geometric trust region's result: the new iteration reaches what the paper's does
    (here it goes further: the paper's ball is zero at a node on the clearance boundary, so its nodes
    cannot slide along the wall)."""
    # 100 accepted steps: measured on this case, the paper's run changes J by less than 1e-8 % after its
    # 50th step and never meets its stopping rule (its ball stays active at the wall node); 600 steps
    # (5.5 min) ended 4.5e-11 relative below the 100th, far inside the 0.5 % compared below.
    paper = OcpSettings(trust_region="paper", max_iterations=100, max_rejections=30, rel_tol=1e-7)
    st, cm, r, _, start, solver, obj = (two_dof_station,) + setup(two_dof_station, 0, 0.0, cache, paper)
    long = optimize(solver, cm, start, obj, paper)
    assert long.iterations > 20  # the paper's steps are small: it needed the long budget
    assert certify_trajectory(cm, long.trajectory).ok
    assert long.objective < evaluate(start, obj).objective
    assert result.objective <= long.objective * (1 + 5e-3)


def test_the_collision_free_free_optimum_is_reached(root, cache):
    """Where the optimum without any clearance constraint is itself collision free, the iteration ends on it
    (within 0.1 %). Found among a few stud_welding segments by solving once without trust region and
    certifying (segment 22 is one at this grid; 10 and 11 are not)."""
    from ecomotion.station.check import load_station

    st = load_station(root / "stations" / "stud_welding", PAPER)
    found = 0
    for k in (10, 11, 22):
        cm, r, _, start, solver, obj = setup(st, k, 1e-8, cache)
        lb = np.tile(r.q_lower, (len(start.q), 1))
        ub = np.tile(r.q_upper, (len(start.q), 1))
        lb[[0, -1]] = ub[[0, -1]] = start.q[[0, -1]]
        s = OcpSettings()
        reg_obj, reg_kw = regularized(obj, solver.problem, s)
        free = solver.solve(start, lb, ub, reg_obj, **reg_kw)
        if not (free.converged and certify_trajectory(cm, free.trajectory).ok):
            continue
        found += 1
        res = optimize(solver, cm, start, obj, s)
        assert res.status == "converged"
        assert res.objective == pytest.approx(evaluate(free.trajectory, obj).objective, rel=1e-3)
    assert found >= 1


def test_a_step_that_fails_its_certificate_is_rejected_and_retried(case):
    st, cm, r, _, start, solver, obj = case
    # no margin, no activation and a huge box: the first large steps cut through the wall
    s = OcpSettings(margin_m=0.0, activation_m=0.0, radius_start_m=50.0)
    res = optimize(solver, cm, start, obj, s)
    rejected = [x for x in res.log if not x.accepted]
    assert rejected and rejected[0].min_clearance_m < cm.d_c + 2e-5
    k = res.log.index(rejected[0])
    assert any(x.accepted for x in res.log[k + 1:])  # a step was accepted after it
    assert certify_trajectory(cm, res.trajectory).ok
    assert evaluate(res.trajectory, obj).objective <= evaluate(start, obj).objective


def test_no_certified_step_returns_the_start(case):
    """When every candidate fails its certificate and no retry is allowed, the verified start comes back."""
    st, cm, r, _, start, solver, obj = case
    s = OcpSettings(margin_m=0.0, activation_m=0.0, radius_start_m=50.0, max_rejections=1)
    res = optimize(solver, cm, start, obj, s)
    assert not res.log[0].accepted and res.log[0].min_clearance_m < cm.d_c
    assert res.status == "fallback" and res.trajectory is start and res.iterations == 0


def test_energy_weight_trades_time_for_energy(two_dof_station, cache):
    out = []
    for ce in (0.0, 1e-7):
        st, cm, r, _, start, solver, obj = (two_dof_station,) + setup(two_dof_station, 0, ce, cache)
        e = evaluate(optimize(solver, cm, start, obj).trajectory, obj)
        out.append((e.travel_time_s, e.energy_nm2s))
    assert out[1][0] > out[0][0] and out[1][1] < out[0][1]


def reversals(qd: np.ndarray) -> int:
    """Direction changes of one joint: sign changes of its velocity (zero-speed samples skipped)."""
    sg = np.sign(qd)
    sg = sg[sg != 0]
    return int(np.sum(sg[1:] != sg[:-1]))


@pytest.fixture(scope="module")
def free_wrist(tmp_path_factory):
    """The tiny station's robot over its table only, moving joints 1-3 with the wrist at the same angles
    at both ends: nothing in the cell asks the wrist to move."""
    import yaml

    from ecomotion.station.check import load_station

    d = yaml.safe_load((Path(__file__).resolve().parents[2] / "stations/tiny/station.yaml").read_text())
    d["environment"] = [d["environment"][0]]
    d["welds"] = [{"name": "a", "joints_deg": [70, 15, -15, 0, 60, 0]}]
    folder = tmp_path_factory.mktemp("free_wrist")
    (folder / "station.yaml").write_text(yaml.safe_dump(d))
    return load_station(folder, PAPER)


@pytest.mark.parametrize("c_e", [0.0, 1e-8])
def test_a_free_wrist_stays_smooth(free_wrist, cache, c_e):
    """The wrist's torques hardly enter the objective, so its motion is nearly free. With the default
    wrist_turns the wrist keeps the tuned motion's turns: the tuned wrist stands still here, so the
    optimised one stays within the 0.25 deg dead band (no reversal counts). Without it, the
    regularisation alone keeps the wrist monotone or with one swing (at most two reversals per joint, no
    node-to-node alternation of the velocity) and travelling far less than without it, with J within 2 %
    of J alone (the optimum of u^T u uses the wrist to unload the main axes: measured 1.7 % at c_e = 1e-8
    with the default velocity weight 3e-2). Holding the wrist costs J little here."""
    st = free_wrist
    cm, r = st.collision_model(), st.robot
    obj = Objective(c_e)
    start = tune_velocity(r.model, np.vstack([st.home, st.welds[0]]), r.qd_max, r.u_max, obj,
                          TimingSettings(N=20)).trajectory
    assert np.abs(np.diff(start.q[:, 3:], axis=0)).max() < 1e-12  # the wrist stands still when tuned
    out = {}
    plain = dict(regularization=0.0, velocity_regularization=0.0, acceleration_regularization=0.0)
    for name, s in (("default", OcpSettings()), ("free", OcpSettings(wrist_turns=False)),
                    ("none", OcpSettings(wrist_turns=False, **plain))):
        solver = cached_solver(r.model, problem_for(r, start.n_phases, 20, s), cache_dir=cache,
                               options=solver_options(s))
        res = optimize(solver, cm, start, obj, s)
        assert res.status == "converged"
        out[name] = res
    held = out["default"].trajectory
    band = wrist.REVERSAL_EXCURSION_RAD
    for j in (3, 4, 5):
        assert np.ptp(wrist.positions_with_turns(held, j)) < band, j
    assert list(wrist.direction_reversals(held)[3:]) == [0, 0, 0]
    tr = out["free"].trajectory
    for j in (3, 4, 5):
        assert reversals(tr.qd[:, j]) <= 2, j
    wrist_travel = lambda t: np.abs(np.diff(t.q[:, 3:], axis=0)).sum()  # noqa: E731
    assert wrist_travel(tr) < 0.6 * wrist_travel(out["none"].trajectory)
    assert wrist_travel(held) < 0.1 * wrist_travel(tr)
    assert out["free"].objective <= out["none"].objective * 1.02
    assert out["default"].objective <= out["free"].objective * 1.02
    print(c_e, {k: v.objective for k, v in out.items()}, wrist_travel(held), wrist_travel(tr))


def test_a_step_that_can_only_repeat_ends_the_iteration(case, monkeypatch):
    """Once the radius is at its floor and the margin at its ceiling where the certificate keeps
    failing, every further subproblem would be the same: the iteration ends there, not after
    max_rejections identical solves; "converged" only if that step would gain less than rel_tol."""
    import dataclasses

    from ecomotion.ocp import trust_region

    st, cm, r, _, start, solver, obj = case
    real = trust_region.certify_trajectory
    calls = []

    def failing_after_the_first(cm_, tr):  # every certificate after the first accepted step fails mid-motion
        cert = real(cm_, tr)
        calls.append(cert.ok)
        if sum(calls) <= 2:  # the start's own certificate and the first step's
            return cert
        k = len(tr.qdd) // 2
        return dataclasses.replace(cert, ok=False, failed_intervals=(k,),
                                   failed_pairs=(cm_.tracker().clearance(tr.q[k], None).pair,))

    monkeypatch.setattr(trust_region, "certify_trajectory", failing_after_the_first)
    s = OcpSettings(max_rejections=200)
    res = optimize(solver, cm, start, obj, s)
    assert res.iterations == 1 and res.status in ("converged", "stalled")
    k = [x.accepted for x in res.log].index(True)
    tail = res.log[k + 1:]
    assert tail and not any(x.accepted for x in tail)
    # the floor radius 1e-4 from 0.3 by halving is 12 rejections: far fewer than max_rejections
    assert len(tail) < 20
    assert tail[-1].radius_min_m == pytest.approx(s.radius_min_m)
    assert (res.status == "converged") == (tail[-1].solved_change < s.rel_tol)
    assert certify_trajectory(cm, res.trajectory).ok


def test_the_projection_onto_the_bounds_keeps_the_midpoint_equations(case):
    """IPOPT keeps a bound only to within its relaxation (1e-8): the solution is clipped onto the bounds, and
    where the clip moves a velocity (a wrist direction bound at 0), the accelerations of its intervals are
    taken again from the velocities, so the velocity equations hold to rounding (the positions' equation is
    off by h/2 times the clip, far inside the verdict's 1e-8)."""
    _, cm, r, path, start, solver, obj = case
    x = solver.initial_point(start)
    lb, ub = np.tile(r.q_lower, (len(start.q), 1)), np.tile(r.q_upper, (len(start.q), 1))
    qd_lb = start.qd - 1.0
    qd_lb[3, 0] = start.qd[3, 0] + 2e-8  # the clip has to move this velocity up by 2e-8
    lbx, ubx = solver.bounds(lb, ub, qd_lb=qd_lb)
    plain = solver.trajectory(np.clip(x, lbx, ubx)).residuals()
    assert plain["qd"] > 1e-8
    projected = solver.trajectory(solver._projected(x, lbx, ubx))
    assert projected.qd[3, 0] == pytest.approx(start.qd[3, 0] + 2e-8, abs=1e-15)
    res = projected.residuals()
    assert res["qd"] < 1e-12  # the velocity equations: exact again
    assert res["q"] <= 2e-8 * start.interval_h.max()  # the positions' equation: by the velocity's own change, h/2 x 2e-8
    assert np.array_equal(projected.q, start.q)


def test_a_stations_optimization_settings_become_step_iiis_settings():
    """settings.optimization over OcpSettings, as the jobs (jobs.params) and benchmarks/bench_ocp.py get them:
    regularize false zeroes the four regularisation weights and nothing else, every other key overrides."""
    from dataclasses import asdict

    from ecomotion.jobs.params import REGULARIZATION_WEIGHTS, settings_of

    built_in = asdict(OcpSettings())
    assert settings_of(None) == built_in == settings_of({"regularize": True})
    paper = settings_of({"regularize": False, "wrist_turns": False, "max_iterations": 7})
    assert all(paper[k] == 0.0 for k in REGULARIZATION_WEIGHTS) and any(built_in[k] > 0 for k in REGULARIZATION_WEIGHTS)
    assert (paper["wrist_turns"], paper["max_iterations"]) == (False, 7)
    changed = {k for k in built_in if paper[k] != built_in[k]}
    assert changed == {k for k in REGULARIZATION_WEIGHTS if built_in[k] != 0.0} | {"wrist_turns", "max_iterations"}
    assert OcpSettings(**paper).wrist_turns is False
