"""The discrete optimal control problem (paper II-E): transcription, compiled kernels, solver and its cache.

Runs on a 2-DOF (J2/J3) reduction of the IRB 6640 with short grids so the file stays fast,
plus one 6-DOF solve.
"""

from __future__ import annotations

import pathlib

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

from ecomotion.dynamics.friction import Friction
from ecomotion.dynamics.objective import Objective, evaluate
from ecomotion.dynamics.symbolic import inverse_dynamics
from ecomotion.ocp import INCONSISTENT_BOUNDS, OcpProblem, OcpSolver, cached_solver
from ecomotion.ocp.kernels import compiled, compiler
from ecomotion.ocp.reference import transcribe_sx
from ecomotion.ocp.transcription import transcribe
from ecomotion.timing import TimingSettings, tune_velocity

URDF = pathlib.Path(__file__).resolve().parents[2] / "workflow/ecomotion/robot/robots/irb6640/irb6640.urdf"
N = 15
C_E = 1e-8  # energy weight with an energy term comparable to the travel time here
QA = np.array([-0.3, 0.2])
QB = np.array([0.6, -0.8])
PATH3 = np.array([[-0.3, 0.2], [0.3, -0.1], [0.2, -0.7], [0.7, -0.9]])


@pytest.fixture(scope="module")
def model() -> pin.Model:
    full = pin.buildModelFromUrdf(str(URDF))
    lock = [full.getJointId(f"joint_{i}") for i in (1, 4, 5, 6)]
    m = pin.buildReducedModel(full, lock, np.zeros(full.nq))
    assert m.nv == 2
    return m


@pytest.fixture(scope="module")
def f_id(model):
    return inverse_dynamics(model)


def problem(model, P=1, n_nodes=N, **kw) -> OcpProblem:
    return OcpProblem(model.nv, P, n_nodes, model.lowerPositionLimit, model.upperPositionLimit,
                      model.velocityLimit, model.effortLimit, **kw)


def start(model, path: np.ndarray, n_nodes: int = N):
    """The velocity-tuned rest-to-rest motion along the path (one phase per piece)."""
    return tune_velocity(model, path, model.velocityLimit, model.effortLimit, Objective(),
                         TimingSettings(N=n_nodes)).trajectory


def ends_fixed(model, init):
    """Joint-limit boxes at every node, q fixed at both ends."""
    m = len(init.q)
    q_lb, q_ub = np.tile(model.lowerPositionLimit, (m, 1)), np.tile(model.upperPositionLimit, (m, 1))
    q_lb[0] = q_ub[0] = init.q[0]
    q_lb[-1] = q_ub[-1] = init.q[-1]
    return q_lb, q_ub


def check_solution(model, sol, init, q_lb=None, q_ub=None, end_torques=False):
    """Converged; midpoint equations, dynamics, limits (also at interval ends if asked), rest, end positions."""
    assert sol.converged, sol.status
    tr = sol.trajectory
    qd_max, u_max = model.velocityLimit, model.effortLimit
    res = tr.residuals()
    assert res["q"] < 1e-7 and res["qd"] < 1e-7, res
    data = model.createData()
    qm, vm = tr.midpoint_state()
    rnea = np.array([pin.rnea(model, data, a, b, c) for a, b, c in zip(qm, vm, tr.qdd)])
    np.testing.assert_allclose(tr.u, rnea, rtol=1e-6, atol=1e-6 * u_max.max())
    # the returned point is projected onto the bounds: limits hold to rounding
    assert np.all(np.abs(tr.qd) <= qd_max) and np.all(np.abs(tr.u) <= u_max * (1 + 1e-14))
    assert np.all(tr.q >= model.lowerPositionLimit - 1e-9) and np.all(tr.q <= model.upperPositionLimit + 1e-9)
    np.testing.assert_array_equal(tr.qd[0], 0.0)
    np.testing.assert_array_equal(tr.qd[-1], 0.0)
    np.testing.assert_allclose(tr.q[[0, -1]], init.q[[0, -1]], atol=1e-12)
    if q_lb is not None:
        assert np.all(tr.q >= q_lb - 1e-9) and np.all(tr.q <= q_ub + 1e-9)
    if end_torques:
        ends = np.array([pin.rnea(model, data, tr.q[k], tr.qd[k], tr.qdd[i]) for i in range(len(tr.qdd))
                         for k in (i, i + 1)])
        assert np.all(np.abs(ends) <= u_max * (1 + 1e-7))
    assert sol.max_violation < 1e-7
    assert np.all(tr.h >= 1e-4 - 1e-12)


@pytest.fixture(scope="module")
def one_phase(model, f_id):
    return OcpSolver(problem(model), f_id)


@pytest.fixture(scope="module")
def line(model):
    return start(model, np.vstack([QA, QB]))


@pytest.fixture(scope="module")
def time_optimal(model, one_phase, line):
    return one_phase.solve(line, *ends_fixed(model, line), Objective(0.0))


FRICTION = Friction([140.0, 85.0], [210.0, 130.0])  # the IRB 6640's J2, J3 estimates
COPPER = np.array([3.2e-6, 1.5e-5])


@pytest.mark.parametrize("kw", [dict(), dict(P=2, state_cost=True, acceleration_cost=True, end_torques=True, collision_slots=2),
                                dict(P=3, l1_trust_region=True, end_torques=True, travel_cost=True),
                                dict(P=2, end_torques=True, friction=FRICTION, electrical=True, copper=COPPER,
                                     travel_cost=True, collision_slots=1),
                                dict(P=1, end_torques=True, electrical=True, copper=COPPER, recovery=0.6,
                                     l1_trust_region=True, acceleration_cost=True),
                                dict(P=2, friction=FRICTION, electrical=True, copper=COPPER, recovery=1.0),
                                dict(P=2, end_torques=True, friction=FRICTION, ramp_time=[0.1, 0.1],
                                     armature=[356.0, 107.0], collision_slots=1),
                                dict(P=3, ramp_time=[0.05, 0.2], acceleration_cost=True),
                                dict(P=1, ramp_time=[0.1, 0.1])])
def test_structured_derivatives_equal_casadi_ad(model, f_id, kw):
    """The hand-assembled gradient, Jacobian and Hessian equal casadi's AD of the same NLP as one SX graph."""
    kw = dict(kw)
    pb = problem(model, kw.pop("P", 1), 3, **kw)
    tr = transcribe(pb, f_id)
    sx = transcribe_sx(pb, f_id)
    X, Pm = ca.SX.sym("x", tr.nx), ca.SX.sym("p", tr.np)
    lf, lg = ca.SX.sym("lf"), ca.SX.sym("lg", tr.ng)
    f, g = sx(X, Pm)
    ref = ca.Function("ref", [X, Pm, lf, lg], [f, g, ca.gradient(f, X), ca.jacobian(g, X),
                                               ca.triu(ca.hessian(lf * f + ca.dot(lg, g), X)[0])])
    rng = np.random.default_rng(7)
    for _ in range(3):
        x, p = rng.normal(size=tr.nx), rng.normal(size=tr.np)
        a_f, a_lg = rng.normal(), rng.normal(size=tr.ng)
        F, G, GR, J, H = (np.array(ca.densify(v)) for v in ref(x, p, a_f, a_lg))
        f1, g1 = (np.array(v) for v in tr.nlp(x, p))
        got = {"f": f1, "g": g1, "grad": np.array(tr.grad_f(x, p)[1]),
               "jac": np.array(ca.densify(tr.jac_g(x, p)[1])), "hess": np.array(ca.densify(tr.hess_lag(x, p, a_f, a_lg)))}
        for name, want in (("f", F), ("g", G), ("grad", GR), ("jac", J), ("hess", H)):
            np.testing.assert_allclose(got[name], want, rtol=1e-10, atol=1e-10 * (1 + np.abs(want).max()),
                                       err_msg=name)


@pytest.mark.skipif(compiler() is None, reason="no C compiler on this machine")
def test_compiled_kernels_equal_the_interpreted_ones(f_id, tmp_path):
    """Every kernel the solver compiles gives the interpreted kernel's values; a second build loads them."""
    full = pin.buildModelFromUrdf(str(URDF))  # 6 DOF: kernels large enough to be compiled
    f6 = inverse_dynamics(full)
    y, lam = ca.SX.sym("y", 18), ca.SX.sym("lam", 6)
    F = ca.Function("rnea_hess", [y, lam], [ca.hessian(ca.dot(lam, f6(y[:6], y[6:12], y[12:])), y)[0]])
    G = compiled(F, tmp_path)
    assert G is not F and list(tmp_path.glob("kernel_rnea_hess_*.casadi"))
    rng = np.random.default_rng(3)
    for _ in range(5):
        a, b = rng.normal(size=18), rng.normal(size=6)
        np.testing.assert_allclose(np.array(G(a, b)), np.array(F(a, b)), rtol=1e-13, atol=1e-9)
    (kernel,) = tmp_path.glob("kernel_rnea_hess_*.casadi")
    stamp = kernel.stat().st_mtime_ns
    again = compiled(F, tmp_path)  # loaded from the cache, not compiled again
    assert kernel.stat().st_mtime_ns == stamp and len(list(tmp_path.glob("kernel_*.casadi"))) == 1
    np.testing.assert_allclose(np.array(again(a, b)), np.array(F(a, b)), rtol=1e-13, atol=1e-9)
    # a whole solver with compiled kernels solves like the interpreted one
    pb = OcpProblem(6, 1, 10, full.lowerPositionLimit, full.upperPositionLimit, full.velocityLimit, full.effortLimit)
    init = start(full, np.array([[0.0] * 6, [0.5, 0.2, -0.3, 0.4, 0.2, 0.1]]), 10)
    lb, ub = ends_fixed(full, init)
    a = OcpSolver(pb, f6).solve(init, lb, ub, Objective(C_E))
    b = OcpSolver(pb, f6, kernel_cache=tmp_path).solve(init, lb, ub, Objective(C_E))
    assert a.converged and b.converged and a.iterations == b.iterations
    assert b.objective == pytest.approx(a.objective, rel=1e-10)


def test_rest_to_rest_solution_is_consistent(model, line, time_optimal):
    check_solution(model, time_optimal, line)
    tr = time_optimal.trajectory
    assert tr.n_phases == 1 and tr.N == N
    assert time_optimal.objective == pytest.approx(evaluate(tr, Objective(0.0)).objective, rel=1e-9)
    assert time_optimal.objective == pytest.approx(tr.duration, rel=1e-9)
    assert tr.duration < line.duration  # better than the velocity-tuned start


def test_end_torques_are_limited_at_both_ends_of_every_interval(model, f_id):
    """With torque limits that bind (velocity limits 3 times the robot's), the midpoint-only solution
    exceeds the torque limit at some interval end; with end_torques it does not, at a slightly longer
    duration."""
    qd_max, u_max = 3 * model.velocityLimit, model.effortLimit
    init = tune_velocity(model, np.vstack([QA, QB]), qd_max, u_max, Objective(), TimingSettings(N=N)).trajectory
    lb, ub = ends_fixed(model, init)
    data = model.createData()

    def worst_end(tr):
        ends = np.array([pin.rnea(model, data, tr.q[k], tr.qd[k], tr.qdd[i]) for i in range(len(tr.qdd))
                         for k in (i, i + 1)])
        return float(np.max(np.abs(ends) / u_max))

    out = {}
    for et in (False, True):
        pb = OcpProblem(2, 1, N, model.lowerPositionLimit, model.upperPositionLimit, qd_max, u_max,
                        end_torques=et)
        sol = OcpSolver(pb, f_id).solve(init, lb, ub, Objective(0.0))
        assert sol.converged and np.all(np.abs(sol.trajectory.u) <= u_max * (1 + 1e-12))
        out[et] = (sol.trajectory.duration, worst_end(sol.trajectory))
    assert out[False][1] > 1.05  # else the test would test nothing
    assert out[True][1] <= 1 + 1e-7
    assert out[False][0] < out[True][0] < 1.05 * out[False][0]


def test_energy_weight_trades_time_for_energy(model, one_phase, line, time_optimal):
    q_lb, q_ub = ends_fixed(model, line)
    sol = one_phase.solve(line, q_lb, q_ub, Objective(C_E))
    check_solution(model, sol, line)
    e0 = evaluate(time_optimal.trajectory, Objective(C_E), model.velocityLimit, model.effortLimit)
    e1 = evaluate(sol.trajectory, Objective(C_E), model.velocityLimit, model.effortLimit)
    assert sol.objective == pytest.approx(e1.objective, rel=1e-9)
    assert e1.energy_nm2s < 0.9 * e0.energy_nm2s
    assert e1.travel_time_s > e0.travel_time_s * 1.01
    assert e1.objective <= e0.objective  # optimal for its own weight
    sol_r = one_phase.solve(line, q_lb, q_ub, Objective(R=C_E * np.eye(2)))  # R = c_e I explicitly
    assert sol_r.objective == pytest.approx(sol.objective, rel=1e-8)


def test_position_box_and_warm_start(model, one_phase, line):
    radius = 0.005
    q_lb, q_ub = line.q - radius, line.q + radius
    q_lb[0] = q_ub[0] = line.q[0]
    q_lb[-1] = q_ub[-1] = line.q[-1]
    cold = one_phase.solve(line, q_lb, q_ub, Objective(C_E))
    check_solution(model, cold, line, q_lb, q_ub)
    tr = cold.trajectory
    assert np.min(np.minimum(tr.q - q_lb, q_ub - tr.q)[1:-1]) < 1e-6  # the box is active somewhere
    again = one_phase.solve(line, q_lb, q_ub, Objective(C_E), warm=cold.warm)
    assert again.converged and again.iterations <= 5
    assert again.objective == pytest.approx(cold.objective, rel=1e-7)
    q_lb2, q_ub2 = tr.q - radius, tr.q + radius
    q_lb2[[0, -1]], q_ub2[[0, -1]] = line.q[[0, -1]], line.q[[0, -1]]
    nxt = one_phase.solve(line, q_lb2, q_ub2, Objective(C_E), warm=cold.warm)
    check_solution(model, nxt, line, q_lb2, q_ub2)
    assert nxt.objective <= cold.objective + 1e-9  # the old solution is feasible for the new box


def test_linear_rows_hold_at_the_solution(model, f_id, line):
    """Collision rows A_k q_k >= b_k and the 1-norm trust region hold at the solution (the free optimum
    breaks both)."""
    pb = problem(model, collision_slots=1)
    s = OcpSolver(pb, f_id)
    M = pb.M
    free = s.solve(line, *ends_fixed(model, line), Objective(0.0))
    d = (QB - QA) / np.linalg.norm(QB - QA)
    side = np.array([-d[1], d[0]])  # the free optimum bows away from the straight line to one side
    bow = (free.trajectory.q - QA) @ side
    a = -np.sign(bow[np.argmax(np.abs(bow))]) * side  # a^T (q - QA) >= -half the bow: the line is inside
    # time-optimal has flat directions: how far the free optimum bows depends on the solver's path (1.0e-2 rad
    # with IPOPT's default barrier start, 0.997e-2 from mu_init 1e-3); enough for a row it breaks by half of it
    assert np.max(np.abs(bow)) > 5e-3
    A = np.zeros((M + 1, 1, 2))
    A[1:-1, 0] = a
    lb = np.full((M + 1, 1), -np.inf)
    lb[1:-1, 0] = a @ QA - 0.5 * np.max(np.abs(bow))
    sol = s.solve(line, *ends_fixed(model, line), Objective(0.0), collision_rows=A, collision_lb=lb)
    check_solution(model, sol, line)
    assert np.min(free.trajectory.q[1:-1] @ a - lb[1:-1, 0]) < -1e-3  # the free optimum breaks the row
    assert np.min(sol.trajectory.q[1:-1] @ a - lb[1:-1, 0]) > -1e-8  # the solution keeps it
    assert sol.objective >= free.objective * (1 - 1e-7)  # (time-optimal here has flat directions)
    # the paper's 1-norm ball: sum_j w_j |q_j - c_j| <= r at every node
    s1 = OcpSolver(problem(model, l1_trust_region=True), f_id)
    W = np.tile([2.0, 1.0], (M + 1, 1))
    r = np.full(M + 1, 0.01)
    r[[0, -1]] = 0.0
    sol1 = s1.solve(line, *ends_fixed(model, line), Objective(0.0), l1_weights=W, l1_center=line.q, l1_radius=r)
    check_solution(model, sol1, line)
    used = np.sum(W * np.abs(sol1.trajectory.q - line.q), axis=1)
    assert np.all(used <= r + 1e-8) and used.max() > 0.99 * r.max()


def test_three_phases_do_not_stop_at_knots(model, f_id):
    init = start(model, PATH3)
    assert init.n_phases == 3
    knots = [N, 2 * N]
    np.testing.assert_allclose(init.qd[knots], 0.0, atol=1e-12)
    sol = OcpSolver(problem(model, 3), f_id).solve(init, *ends_fixed(model, init), Objective(0.0))
    check_solution(model, sol, init)
    tr = sol.trajectory
    assert tr.n_phases == 3
    assert np.all(np.abs(tr.qd[knots]).max(axis=1) > 1e-2)  # no more stops
    assert tr.duration < 0.95 * init.duration
    np.testing.assert_allclose(np.diff(tr.t[::N]), N * tr.h, rtol=1e-12)


def test_six_dof_irb6640(tmp_path):
    full = pin.buildModelFromUrdf(str(URDF))
    init = start(full, np.array([[0.0] * 6, [0.8, 0.3, -0.4, 0.5, 0.3, 0.2]]), 20)
    pb = OcpProblem(6, 1, 20, full.lowerPositionLimit, full.upperPositionLimit, full.velocityLimit,
                    full.effortLimit, end_torques=True)
    sol = OcpSolver(pb, inverse_dynamics(full), kernel_cache=tmp_path).solve(
        init, *ends_fixed(full, init), Objective(C_E))
    check_solution(full, sol, init, end_torques=True)
    assert sol.objective < evaluate(init, Objective(C_E)).objective


def test_infeasible_bounds_report_failure(model, f_id, line):
    pb = OcpProblem(2, 1, N, model.lowerPositionLimit, model.upperPositionLimit, model.velocityLimit,
                    model.effortLimit, h_max=1e-3)  # at most N h_max qd_max of travel: far too short
    s = OcpSolver(pb, f_id, options={"max_iter": 200})
    q_lb, q_ub = ends_fixed(model, line)
    sol = s.solve(line, q_lb, q_ub, Objective(0.0))
    assert not sol.converged and sol.status not in ("Solve_Succeeded", "Solved_To_Acceptable_Level")
    q_lb2 = q_lb.copy()
    q_lb2[3] = q_ub[3] + 0.1  # crossed boxes are not passed to IPOPT
    sol2 = s.solve(line, q_lb2, q_ub, Objective(0.0))
    assert not sol2.converged and sol2.status == INCONSISTENT_BOUNDS and sol2.warm is None


def test_state_cost_parameter(model, f_id, one_phase, line):
    q_lb, q_ub = ends_fixed(model, line)
    with pytest.raises(ValueError, match="state_cost"):
        one_phase.solve(line, q_lb, q_ub, Objective(C_E, Q=np.eye(4)))
    sq = OcpSolver(problem(model, state_cost=True), f_id)
    a = sq.solve(line, q_lb, q_ub, Objective(C_E))
    b = one_phase.solve(line, q_lb, q_ub, Objective(C_E))
    assert a.objective == pytest.approx(b.objective, rel=1e-7)
    Q = np.diag([0.0, 0.0, 1.0, 1.0])  # penalise joint speeds
    c = sq.solve(line, q_lb, q_ub, Objective(C_E, Q=Q))
    assert c.converged
    assert c.objective == pytest.approx(evaluate(c.trajectory, Objective(C_E, Q=Q)).objective, rel=1e-9)
    assert c.objective > a.objective


def test_travel_term_leaves_monotone_motions_alone(model, f_id, one_phase, line):
    """The 1-norm travel term sum_j V_j sum_i |q_{i+1,j} - q_ij| is a constant V . |q_end - q_start| for joints
    that move monotonically: same motion as without it, objective higher by exactly that constant; a joint
    made to turn back pays for its extra travel."""
    q_lb, q_ub = ends_fixed(model, line)
    plain = one_phase.solve(line, q_lb, q_ub, Objective(C_E))
    assert np.all(np.diff(plain.trajectory.q, axis=0) * (QB - QA) >= -1e-12)  # both joints move monotonically
    V = np.array([0.05, 0.2])  # [s/rad]
    tv = OcpSolver(problem(model, travel_cost=True), f_id)
    sol = tv.solve(line, q_lb, q_ub, Objective(C_E), travel_weights=V)
    check_solution(model, sol, line)
    np.testing.assert_allclose(sol.trajectory.q, plain.trajectory.q, atol=1e-6)
    assert sol.objective == pytest.approx(plain.objective + V @ np.abs(QB - QA), rel=1e-7)  # slacks at |dq| to tol
    # a box that makes joint 2 go past its end value and come back: the travel slacks count the way back
    lb, ub = q_lb.copy(), q_ub.copy()
    mid = len(line.q) // 2
    lb[mid, 1] = ub[mid, 1] = QB[1] - 0.2
    a = one_phase.solve(line, lb, ub, Objective(C_E))
    b = tv.solve(line, lb, ub, Objective(C_E), travel_weights=V)
    assert a.converged and b.converged
    travel = np.abs(np.diff(b.trajectory.q, axis=0)).sum(axis=0)
    assert travel[1] >= np.abs(QB[1] - QA[1]) + 0.4 - 1e-9
    assert b.objective == pytest.approx(evaluate(b.trajectory, Objective(C_E)).objective + V @ travel, rel=1e-7)
    assert b.objective >= a.objective + V @ travel - 1e-7


def test_bad_inputs_raise(model, one_phase, line):
    q_lb, q_ub = ends_fixed(model, line)
    with pytest.raises(ValueError):
        one_phase.solve(line, q_lb[:-1], q_ub[:-1], Objective())
    with pytest.raises(ValueError):
        one_phase.solve(start(model, PATH3), q_lb, q_ub, Objective())
    with pytest.raises(ValueError):
        problem(model, 0)


def test_cached_solver_loads_and_agrees(model, line, tmp_path):
    q_lb, q_ub = ends_fixed(model, line)
    pb = problem(model)
    first = cached_solver(model, pb, cache_dir=tmp_path)
    assert not first.loaded
    files = list(tmp_path.glob("ocp_*.casadi"))
    assert len(files) == 1
    second = cached_solver(model, pb, cache_dir=tmp_path)
    assert second.loaded
    a = first.solve(line, q_lb, q_ub, Objective(C_E))
    b = second.solve(line, q_lb, q_ub, Objective(C_E))
    assert a.converged and b.converged and a.iterations == b.iterations
    np.testing.assert_allclose(b.trajectory.q, a.trajectory.q, atol=1e-10)
    w = second.solve(line, q_lb, q_ub, Objective(C_E), warm=a.warm)  # the warm-start solver is in the file
    assert w.converged and w.iterations <= 5
    assert cached_solver(model, problem(model, end_torques=True), cache_dir=tmp_path) is not None
    assert len(list(tmp_path.glob("ocp_*.casadi"))) == 2  # another problem, another file
    files[0].write_bytes(b"garbage")  # a corrupt file is rebuilt
    assert not cached_solver(model, pb, cache_dir=tmp_path).loaded
    assert cached_solver(model, pb, cache_dir=tmp_path).loaded
    assert not list(tmp_path.glob("*.tmp"))


def test_torque_rate_rows_limit_the_profile(model, f_id, line):
    """With a torque-rate limit the time-optimal motion's gearbox torque profile (holds at both ends, the
    interval torques between) changes by at most rho per second; without it the same motion steps from
    the hold to full torque in half an interval, far beyond."""
    from ecomotion.dynamics.torque_rate import TorqueRateLimit, gravity_rows, rate_ratio

    rate = TorqueRateLimit.from_ramp(model.effortLimit, 0.1)
    pb = problem(model, ramp_time=model.effortLimit / rate.limits, armature=np.zeros(2))
    solver = OcpSolver(pb, f_id)
    holds = tuple(gravity_rows(model, line.q[[0, -1]]))
    free = OcpSolver(problem(model), f_id).solve(line, *ends_fixed(model, line), Objective(0.0))
    sol = solver.solve(line, *ends_fixed(model, line), Objective(0.0), rate_holds=holds)
    check_solution(model, sol, line)
    assert rate_ratio(model, free.trajectory, rate)["rate_ratio"] > 3.0
    assert rate_ratio(model, sol.trajectory, rate)["rate_ratio"] <= 1 + 1e-6
    assert sol.trajectory.duration > free.trajectory.duration  # the ramps cost time
