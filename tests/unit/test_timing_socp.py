"""The convex solve of step (ii): against an independent IPOPT formulation, row pruning, statuses."""

from __future__ import annotations

from pathlib import Path

import casadi as ca
import numpy as np
import pinocchio as pin
import pytest

import ecomotion
import ecomotion.steps.tune as pipeline
import ecomotion.timing.socp as socp
from ecomotion.dynamics.objective import Objective
from ecomotion.station.check import load_station
from ecomotion.station.station import segments
from ecomotion.timing import ConvexSolveError, TimingSettings, tune_velocity
from ecomotion.timing.constraints import grid_cost, grid_feasible, piece_grid
from ecomotion.timing.socp import solve_piece, status_name

URDF = Path(ecomotion.__file__).resolve().parent / "robot" / "robots" / "irb6640" / "irb6640.urdf"
ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def robot():
    model = pin.buildModelFromUrdf(str(URDF))
    model.inertias[6] = model.inertias[6] + pin.Inertia(30.0, np.array([0.3, 0.0, 0.05]), np.diag([0.3] * 3))
    return model


@pytest.fixture(scope="module")
def grids(robot):
    """A torque-limited main-axis move, and a random one, on K = 30 intervals."""
    qd = robot.velocityLimit
    big = piece_grid(robot, np.array([-2.6, -0.9, -2.6, -4.5, -1.9, -5.5]), np.array([2.6, 1.3, 1.0, 4.5, 1.9, 5.5]),
                     30, qd)
    rng = np.random.default_rng(3)
    lo, hi = np.maximum(robot.lowerPositionLimit, -3), np.minimum(robot.upperPositionLimit, 3)
    qa, qb = lo + (hi - lo) * rng.uniform(0.2, 0.8, (2, 6))
    return [big, piece_grid(robot, qa, qb, 30, qd)]


def ipopt_reference(grid, u_max, c_e: float) -> float:
    """The same discretised problem written directly as a smooth NLP in (b, y) and solved by IPOPT:
    min sum 2 ds_k (1 + c_e |tau_k|^2) / (y_k + y_{k+1}), y^2 <= b, torque rows within +-u_max."""
    K = grid.K
    b_i, y_i = ca.SX.sym("b", K - 1), ca.SX.sym("y", K - 1)
    b = ca.vertcat(0, b_i, 0)
    y = ca.vertcat(0, y_i, 0)
    rows = grid.rows
    cons, J = [], 0
    for k in range(K):
        taus = [ca.DM(rows.left[f, k]) * b[k] + ca.DM(rows.right[f, k]) * b[k + 1] + ca.DM(rows.const[f, k])
                for f in range(3)]
        cons += [t / ca.DM(u_max) for t in taus]
        tm = taus[0]
        J += 2 * grid.ds[k] * (1 + c_e * ca.dot(tm, tm)) / (y[k] + y[k + 1])
    g = ca.vertcat(*cons, y_i**2 - b_i)
    solver = ca.nlpsol("ref", "ipopt", {"x": ca.vertcat(b_i, y_i), "f": J, "g": g},
                       {"ipopt": {"print_level": 0, "sb": "yes", "tol": 1e-12}, "print_time": False})
    s_in = grid.s[1:-1]
    b0 = 0.01 * min(grid.b_max, 1.0) * s_in * (1 - s_in)
    ng = 3 * K * grid.d.size
    sol = solver(x0=np.concatenate([b0, 0.9 * np.sqrt(b0)]), lbx=np.zeros(2 * (K - 1)),
                 ubx=np.concatenate([np.full(K - 1, grid.b_max), np.full(K - 1, np.sqrt(grid.b_max))]),
                 lbg=np.concatenate([-np.ones(ng), np.full(K - 1, -np.inf)]),
                 ubg=np.concatenate([np.ones(ng), np.zeros(K - 1)]))
    assert solver.stats()["success"]
    return float(sol["f"])


@pytest.mark.parametrize("c_e", [0.0, 1e-8])
def test_cone_program_matches_an_independent_ipopt_formulation(robot, grids, c_e):
    u_max = np.asarray(robot.effortLimit, float)
    for grid in grids:
        sol = solve_piece(grid, u_max, Objective(c_e=c_e))
        assert sol.status == "optimal" and sol.solver_status == "Solved"
        assert grid_feasible(grid, sol.b, u_max, tol=1e-6)
        assert sol.objective == pytest.approx(ipopt_reference(grid, u_max, c_e), rel=1e-6)
        assert sol.objective == pytest.approx(grid_cost(grid, sol.b, Objective(c_e=c_e))[1], rel=1e-12)


@pytest.mark.parametrize("c_e", [0.0, 1e-8])
def test_our_sparse_matrices_solve_as_scipys_do(robot, grids, c_e, monkeypatch):
    """Clarabel reads the CSC matrices of timing.rows as it reads scipy.sparse.csc_matrix: the same
    solutions bit for bit, the same iterations, the same canonical-format flag."""
    import scipy.sparse as sp

    u_max = np.asarray(robot.effortLimit, float)
    ours = [solve_piece(grid, u_max, Objective(c_e=c_e)) for grid in grids]
    program = socp.cone_program

    def with_scipy(*args, **kwargs):
        P, q, A, b, *rest = program(*args, **kwargs)
        A2 = sp.csc_matrix((A.data, A.indices, A.indptr), shape=A.shape)
        assert A2.has_canonical_format == A.has_canonical_format
        return (sp.csc_matrix((P.data, P.indices, P.indptr), shape=P.shape), q, A2, b, *rest)

    monkeypatch.setattr(socp, "cone_program", with_scipy)
    for mine, grid in zip(ours, grids):
        theirs = solve_piece(grid, u_max, Objective(c_e=c_e))
        assert np.array_equal(mine.b, theirs.b) and mine.objective == theirs.objective
        assert mine.iterations == theirs.iterations and mine.solver_status == theirs.solver_status


def test_duplicate_entries_are_flagged_as_scipy_flags_them():
    import scipy.sparse as sp

    from ecomotion.timing.rows import Rows

    rows = Rows()
    rows.block(np.zeros(2))
    rows.entries(np.array([0, 1, 1]), np.array([1, 0, 0]), np.array([1.0, 2.0, 3.0]))
    A, _ = rows.matrix(2)
    assert not A.has_canonical_format
    assert not sp.csc_matrix((A.data, A.indices, A.indptr), shape=A.shape).has_canonical_format


def test_pruned_rows_are_implied(robot, grids, monkeypatch):
    """Dropping implied torque rows changes neither the optimum nor feasibility on every row."""
    u_max = np.asarray(robot.effortLimit, float)
    grid = grids[0]
    need_hi, need_lo = socp._needed_rows(grid, u_max, -np.ones_like(grid.g), np.ones_like(grid.g))
    assert 0 < need_hi.sum() + need_lo.sum() < 0.7 * 2 * need_hi.size  # it prunes, and keeps some
    pruned = solve_piece(grid, u_max, Objective(c_e=1e-8))
    monkeypatch.setattr(socp, "_needed_rows", lambda g, *a: (np.ones(g.rows.left.shape, bool),) * 2)
    full = solve_piece(grid, u_max, Objective(c_e=1e-8))
    assert pruned.objective == pytest.approx(full.objective, rel=1e-6)
    assert grid_feasible(grid, pruned.b, u_max, tol=1e-6)


def test_status_names():
    assert [status_name(s) for s in ("Solved", "AlmostSolved", "MaxIterations", "InsufficientProgress",
                                     "PrimalInfeasible")] == \
        ["optimal", "acceptable", "max_iterations", "insufficient_progress", "infeasible"]


def test_a_solve_that_does_not_converge_is_an_error_naming_the_piece(robot):
    path = np.array([[0.1] * 6, [1.5, 0.5, -0.5, 1, 1, 1], [0.0, 0.2, -0.3, 0.0, 0.5, 0.0]])
    with pytest.raises(ConvexSolveError) as e:
        tune_velocity(robot, path, robot.velocityLimit, robot.effortLimit, Objective(c_e=1e-8),
                      TimingSettings(clarabel={"max_iter": 3}))
    assert e.value.status == "max_iterations" and "piece 1 of 2" in str(e.value) and "MaxIterations" in str(e.value)


def test_reduced_accuracy_is_reported_as_acceptable(robot):
    tight = {"tol_gap_abs": 1e-15, "tol_gap_rel": 1e-15, "tol_feas": 1e-15, "max_iter": 60}
    r = tune_velocity(robot, np.array([[0.1] * 6, [1.5, 0.5, -0.5, 1, 1, 1]]), robot.velocityLimit,
                      robot.effortLimit, Objective(c_e=1e-8), TimingSettings(clarabel=tight))
    assert r.status == "acceptable" and {p.status for p in r.pieces} == {"acceptable"}


def test_tune_step_rows_carry_the_solver_status(monkeypatch):
    st = load_station(ROOT / "stations" / "tiny")
    sg = segments(st)[0]
    path = np.vstack([sg.q_start, sg.q_end])
    traj, row = pipeline.tune_step(st, 0, path, 1e-8, 8)
    assert row["status"] == "ok" and row["solver_status"] == "optimal" and traj is not None
    monkeypatch.setattr(pipeline, "TimingSettings", lambda N: TimingSettings(N=N, clarabel={"max_iter": 3}))
    traj, row = pipeline.tune_step(st, 0, path, 1e-8, 8)
    assert traj is None and row["status"] == "failed" and row["solver_status"] == "max_iterations"
    assert "MaxIterations" in row["reason"]
    traj, row = pipeline.tune_step(st, 0, None, 1e-8, 8)
    assert traj is None and row["solver_status"] == "not_solved"
