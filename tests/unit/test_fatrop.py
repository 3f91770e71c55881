"""fatrop as step (iii)'s subproblem solver: the stage layout, its derivatives, the same optimum as IPOPT.

On the 2-DOF reduction of the IRB 6640 of test_ocp (short grids) and on the two_dof station with the
default dynamics (drive model, torque-rate limit, the trust-region iteration).
"""

from __future__ import annotations

import casadi as ca
import numpy as np
import pytest

from test_ocp import COPPER, FRICTION, QA, QB, ends_fixed, f_id, model, problem, start  # noqa: F401 (fixtures)

from ecomotion.dynamics.objective import Objective
from ecomotion.ocp import OcpSettings, OcpSolver, cached_solver, optimize
from ecomotion.ocp.fatrop import FatropSolver
from ecomotion.ocp.stages import stage_layout, stage_nlp
from ecomotion.ocp.trust_region import problem_for, solver_options

KINDS = [dict(P=1), dict(P=2, end_torques=True, friction=FRICTION, ramp_time=[0.1, 0.1], armature=[356.0, 107.0],
                         collision_slots=1, state_cost=True, acceleration_cost=True),
         dict(P=3, electrical=True, copper=COPPER, recovery=0.6, travel_cost=True, ramp_time=[0.05, 0.2])]


@pytest.mark.parametrize("kw", KINDS)
def test_the_layout_is_fatrops_structure(model, kw):
    """Sizes add up, every IPOPT variable but the times has a stage copy, every IPOPT row but the time rows,
    the dynamics' and the first rate rows (stage 0's rows against the fixed state s_0) is a stage row exactly
    once, and the structure is that of x_0, u_0, ..., x_M."""
    kw = dict(kw)
    pb = problem(model, kw.pop("P"), 4, **kw)
    lay = stage_layout(pb)
    s = lay.structure
    assert s["N"] == pb.M and len(s["nx"]) == len(s["nu"]) == len(s["ng"]) == pb.M + 1
    assert sum(s["nx"]) + sum(s["nu"]) == lay.nw
    assert sum(s["nx"][1:]) + sum(s["ng"]) == lay.ng  # a gap row per state of the next stage
    solver = OcpSolver.__new__(OcpSolver)
    solver._setup(pb, "ipopt", None)
    copied = set(lay.ip_x[lay.ip_x >= 0].tolist())
    o = solver._off
    times = set(range(o["ts"], o["h"]))  # t_s, t_f follow from the h
    assert copied | times == set(range(solver.nx)) and not copied & times
    rows = lay.ip_row[lay.ip_row >= 0]
    assert len(rows) == len(set(rows.tolist()))
    ro = solver._roff
    dyn_and_time = set(range(ro["dyn"], ro["ends"]))
    n = pb.n
    rate0 = set(range(ro["ng"] - 4 * n, ro["ng"] - 2 * n)) if pb.ramp_time is not None else set()
    assert lay.slots["rate0"].sum() == len(rate0)
    assert set(rows.tolist()) | dyn_and_time | rate0 == set(range(solver.ng))
    assert not set(rows.tolist()) & (dyn_and_time | rate0)


@pytest.mark.parametrize("kw", KINDS)
def test_stage_rows_are_the_ipopt_rows_on_a_consistent_motion(model, f_id, kw):
    """At a motion that keeps the midpoint equations (a velocity-tuned start), the stage NLP's objective
    equals the IPOPT NLP's and every stage row that copies an IPOPT row has its value; the gap rows vanish."""
    kw = dict(kw)
    P = kw.pop("P")
    path = np.vstack([QA + (QB - QA) * t for t in np.linspace(0, 1, P + 1)])
    pb = problem(model, P, 4, **kw)
    init = start(model, path, 4)
    fs = FatropSolver(pb, f_id, fallback=False)
    rng = np.random.default_rng(3)
    p = fs.parameters(Objective(1e-8), rng.normal(size=(pb.M + 1, pb.collision_slots, pb.n)),
                      qdd_weights=[1e-3, 2e-3], travel_weights=[0.1, 0.2])
    x = fs.initial_point(init)
    holds = (rng.normal(size=2), rng.normal(size=2))
    w = fs.to_stages(x, holds)
    f, g = fs.evaluate_constraints(x, p)
    snlp = stage_nlp(pb, f_id)
    fw, gw = (np.array(v).ravel() for v in snlp.nlp(w, p))
    assert fw == pytest.approx(f, rel=1e-12)
    lay = fs.layout
    m = lay.ip_row >= 0
    np.testing.assert_allclose(gw[m], g[lay.ip_row[m]], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(gw[lay.slots["gap"]], 0.0, atol=1e-9)
    np.testing.assert_allclose(fs.from_stages(w), x, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("kw", KINDS)
def test_structured_stage_derivatives_equal_casadi_ad(model, f_id, kw):
    """The stage NLP's gradient, Jacobian and Hessian (and the Lagrangian's gradient) equal casadi's AD."""
    kw = dict(kw)
    pb = problem(model, kw.pop("P"), 3, **kw)
    snlp = stage_nlp(pb, f_id)
    lay = snlp.layout
    W, Pm = ca.MX.sym("w", lay.nw), ca.MX.sym("p", snlp.nlp.size1_in(1))
    lf, lg = ca.MX.sym("lf"), ca.MX.sym("lg", lay.ng)
    f, g = snlp.nlp(W, Pm)
    lag = lf * f + ca.dot(lg, g)
    ref = ca.Function("ref", [W, Pm, lf, lg], [ca.gradient(f, W), ca.jacobian(g, W), ca.gradient(lag, W),
                                               ca.hessian(lag, W)[0]])
    rng = np.random.default_rng(5)
    for _ in range(2):
        w, p = rng.normal(size=lay.nw), rng.normal(size=Pm.numel())
        w[2 * pb.n::lay.nxs + lay.nus] = 0.02  # time steps near the problem's
        a_f, a_lg = rng.normal(), rng.normal(size=lay.ng)
        GR, J, GL, H = (np.array(ca.densify(v)) for v in ref(w, p, a_f, a_lg))
        np.testing.assert_allclose(np.array(snlp.grad_f(w, p)).ravel(), GR.ravel(), rtol=1e-9, atol=1e-9)
        np.testing.assert_allclose(np.array(ca.densify(snlp.jac_g(w, p)[1])), J, rtol=1e-9, atol=1e-9)
        gl, h = snlp.hess_lag(w, p, a_f, a_lg)
        np.testing.assert_allclose(np.array(gl).ravel(), GL.ravel(), rtol=1e-9, atol=1e-8)
        np.testing.assert_allclose(np.array(ca.densify(h)), H, rtol=1e-8, atol=1e-8)


def test_the_paper_trust_region_has_no_stage_layout(model):
    with pytest.raises(ValueError, match="1-norm trust region"):
        stage_layout(problem(model, 1, 3, l1_trust_region=True))


@pytest.mark.parametrize("kw", [dict(acceleration_cost=True),
                                dict(end_torques=True, friction=FRICTION, ramp_time=[0.1, 0.1],
                                     armature=[356.0, 107.0], state_cost=True, acceleration_cost=True)])
def test_fatrop_reaches_ipopts_optimum(model, f_id, kw):
    """The same subproblem (joint limits, both ends fixed, two phases) solved by fatrop without the IPOPT
    fallback and by IPOPT: both converge, to the same objective and motion. (With the acceleration term:
    without it the midpoint rule's free mode and the split of the time between the phases leave optima
    that differ by some 1e-4 in J, which each solver may reach. fatrop stops at its tolerance of 1e-6
    (ocp/fatrop.py, FATROP_OPTIONS), where the barrier still holds J some 1e-6 above the optimum.)"""
    path = np.vstack([QA, 0.5 * (QA + QB) + [0.2, 0.1], QB])
    pb = problem(model, 2, 8, **kw)
    init = start(model, path, 8)
    obj = Objective(1e-8)
    extra = dict(qdd_weights=[1e-3, 1e-3])
    ip = OcpSolver(pb, f_id).solve(init, *ends_fixed(model, init), obj, **extra)
    fs = FatropSolver(pb, f_id, fallback=False)
    fa = fs.solve(init, *ends_fixed(model, init), obj, **extra)
    assert ip.converged and fa.converged, (ip.status, fa.status)
    assert not fa.ipopt_fallback and fs.fallbacks == 0
    assert fa.objective == pytest.approx(ip.objective, rel=1e-5)
    assert fa.max_violation < 1e-8
    np.testing.assert_allclose(fa.trajectory.q, ip.trajectory.q, atol=1e-3)
    # warm started from the optimum with the warm options: the same point in a few iterations
    again = fs.solve(fa.trajectory, *ends_fixed(model, init), obj, fa.warm, **extra)
    assert again.converged and again.objective == pytest.approx(ip.objective, rel=1e-5)
    assert again.iterations < fa.iterations


def test_trust_region_iteration_on_fatrop_matches_ipopt(two_dof_default, tmp_path):
    """Step (iii) on the two_dof station with the default dynamics, by fatrop and by IPOPT: the same J
    (within 0.1 %), both converged and certified, and fatrop needed no IPOPT fallback; the fatrop solver
    loads from the cache and solves alike."""
    from test_trust_region import setup

    st = two_dof_default
    runs = {}
    for method in ("ipopt", "fatrop"):
        settings = OcpSettings(method=method)
        cm, r, _, start_, solver, obj = setup(st, 0, 1e-8, tmp_path, settings)
        assert isinstance(solver, FatropSolver) == (method == "fatrop")
        runs[method] = optimize(solver, cm, start_, obj, settings)
    ip, fa = runs["ipopt"], runs["fatrop"]
    assert ip.status == fa.status == "converged", (ip.reason, fa.reason)
    assert fa.ipopt_fallbacks == 0
    assert fa.objective == pytest.approx(ip.objective, rel=1e-3)
    assert fa.objective < fa.start_objective
    settings = OcpSettings(method="fatrop")
    pb = problem_for(r, start_.n_phases, 10, settings)
    again = cached_solver(r.model, pb, cache_dir=tmp_path, method="fatrop", options=solver_options(settings))
    assert again.loaded and isinstance(again, FatropSolver)


def test_options_hold_after_the_structure_changes(model, f_id):
    """casadi 3.8 drops fatrop's options when a stage's count of inequality rows changes (a linearised pair
    comes into use): each structure gets its own nlpsol, so an iteration limit of 3 holds in every solve."""
    pb = problem(model, 1, 8, acceleration_cost=True, collision_slots=1)
    init = start(model, np.vstack([QA, QB]), 8)
    fs = FatropSolver(pb, f_id, options={"max_iter": 3}, fallback=False)
    A = np.zeros((9, 1, 2))
    A[:, 0, 0] = 1.0
    for lb in (-np.inf, -np.inf, -10.0, -10.0, -np.inf):
        sol = fs.solve(init, *ends_fixed(model, init), Objective(1e-8), qdd_weights=[1e-3, 1e-3], collision_rows=A,
                       collision_lb=np.full((9, 1), lb))
        assert not sol.converged and sol.iterations <= 4, (lb, sol.status, sol.iterations)
