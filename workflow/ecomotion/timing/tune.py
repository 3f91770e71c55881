"""Velocity tuning of a whole path (paper II-B): per piece the convex solve, re-grid, resampling, time scale.

The robot rests at every vertex, so the objective separates and every linear
piece is tuned on its own: grid arrays (:mod:`.constraints`), the cone program
(:mod:`.socp`, the global optimum of the discretised problem), then one phase
of N equal intervals (:mod:`.parametrize`). The phases are joined into one
:class:`~ecomotion.dynamics.trajectory.MidpointTrajectory`.

The phase has N intervals of equal duration with constant acceleration on each,
a coarser and differently placed grid than the convex problem's. Resampled
directly, it cuts the corners of the convex profile (up to 0.6 % longer at
N = 50 on long moves, measured) and overshoots the torque limit between its
nodes. So the piece is solved again on the phase's own nodes (re-grid): on
s-grid nodes at equal times of the previous solution, the convex profile is
piecewise linear in s exactly where the phase is, and its torque limits sit
where the dense check looks, at both ends and the middle of every phase
interval. The profile is resampled again, and that is repeated while the
resampled phase is more than ``regrid_tol`` longer or shorter than its convex
solution (its intervals not yet of equal duration), at least once and at most
``max_regrids`` times. Last, the phase gets its best uniform time scale within
the limits (:func:`.parametrize.scale_phase`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import pinocchio as pin

from ..dynamics.friction import Friction, active
from ..dynamics.objective import Evaluation, Objective, evaluate
from ..dynamics.torque_rate import TorqueRateLimit, gravity_rows
from ..dynamics.trajectory import MidpointTrajectory
from ..errors import SolverError
from .constraints import MIN_PIECE_LENGTH, PieceGrid, cost_weights, piece_grid, split_pieces, static_torque_ratio
from .parametrize import node_s, node_speeds, resample, rnea_rows, scale_phase
from .socp import CONVERGED, ConvexSolveError, PieceSolution, RateTerm, solve_piece


@dataclass(frozen=True)
class TimingSettings:
    """Settings of :func:`tune_velocity`.

    K: equal s-intervals per linear piece of the first convex solve, which only
       places the phase's nodes; the final solve is on those N + 1 nodes. Measured
       on the 180 pieces of stud_welding and two_dof at 4 weights: K = 30, 40, 50
       need 290, 226, 209 re-grids (6564 interior-point iterations at 50, the
       fewest), with the same travel times to 0.01 %.
    N: intervals per phase of the resampled midpoint trajectory.
    clarabel: Clarabel settings overriding :data:`.socp.DEFAULT_CLARABEL`.
    torque_margin: fraction of u_max held back in the convex problem (0: none).
    regrid_tol: re-grid again while the resampled phase's duration differs from its
       convex solution's by more than this fraction.
    max_regrids: at most this many re-grid solves per piece (at least 1).
    min_piece_length: pieces with ||d|| below this [rad] are dropped.
    """

    K: int = 50
    N: int = 50
    clarabel: dict = field(default_factory=dict, hash=False)
    torque_margin: float = 0.0
    regrid_tol: float = 1e-4
    max_regrids: int = 3
    min_piece_length: float = MIN_PIECE_LENGTH


@dataclass(frozen=True)
class TimingResult:
    """Result of :func:`tune_velocity`.

    trajectory: the resampled midpoint trajectory (one phase per kept piece).
    evaluation: :func:`ecomotion.dynamics.objective.evaluate` of it (with qd_max, u_max).
    convex_duration_s: duration of the (last) convex solutions on their s-grids [s].
    convex_objective: their objective (same J as ``evaluation.objective`` but on the s-grids).
    convex_energy_nm2s: their energy sum dt tau^T tau on the s-grids [N^2 m^2 s].
    status: "optimal" if every piece's cone program was solved to Clarabel's full
        tolerances, "acceptable" if some only to its reduced ones (relative gap
        5e-5) or a piece's tangent iteration still descended at its cap
        (:data:`~.socp.SCP_MAX_ITERATIONS`); a solve that converged to neither raises :class:`ConvexSolveError`.
    solve_time_s: wall time of the whole call (grids, cone programs, resampling) [s].
    grid_points: s-grid points of the last convex solutions, summed over the pieces.
    iterations: total interior-point iterations, all solves.
    time_scale: per phase, the uniform time scale lambda applied after resampling
        (> 1: slowed down to meet the limits, < 1: sped up into the room it left).
    regrids: per phase, the number of re-grid solves.
    pieces: the per-piece convex solutions (of the last re-grid).
    """

    trajectory: MidpointTrajectory
    evaluation: Evaluation
    convex_duration_s: float
    status: str
    solve_time_s: float
    grid_points: int
    iterations: int
    convex_objective: float = float("nan")
    convex_energy_nm2s: float = float("nan")
    time_scale: tuple = ()
    regrids: tuple = ()
    pieces: tuple = ()


def _tune_piece(model, data, grid: PieceGrid, qd_max, u_max, objective, settings: TimingSettings,
                friction: Friction | None = None, rate: TorqueRateLimit | None = None):
    """(last solution, scaled phase, iterations, re-grids, time scale) of one piece (see the module docstring)."""
    hi = np.tile(np.where(np.isfinite(u_max), 1.0 - settings.torque_margin, np.inf), (grid.K, 1))
    term = None
    if rate is not None:  # the piece's torque profile runs from the hold at q_a to the hold at q_b
        holds = gravity_rows(model, np.vstack([grid.q_a, grid.q_b]))
        term = RateTerm(rate.limits, holds[0], holds[1], np.asarray(model.armature, float).copy())
    sol = solve_piece(grid, u_max, objective, (-hi, hi), settings.clarabel, rate=term)
    iterations, regrids = sol.iterations, 0
    ph = resample(model, data, grid, sol.b, settings.N, friction)
    hi = np.tile(hi[:1], (settings.N, 1))
    while regrids < settings.max_regrids:
        nodes = piece_grid(model, grid.q_a, grid.q_b, settings.N, qd_max, data, s=node_s(ph, grid),
                           friction=friction)
        b0 = node_speeds(ph, grid) ** 2 if nodes.rows.speed is not None or term is not None else None
        try:
            new = solve_piece(nodes, u_max, objective, (-hi, hi), settings.clarabel, b0=b0, rate=term)
        except ConvexSolveError:
            if regrids == 0:
                raise
            break  # keep the last converged re-grid; the time scale restores the limits
        regrids += 1
        iterations += new.iterations
        sol, grid, ph = new, nodes, resample(model, data, nodes, new.b, settings.N, friction)
        if abs(ph.duration / sol.duration_s - 1.0) <= settings.regrid_tol:
            break
    try:
        ph, lam = scale_phase(model, ph, qd_max, u_max, objective, friction, rate)
    except ValueError as e:
        raise SolverError(f"velocity tuning: {e}") from None
    return sol, ph, iterations, regrids, lam


def _rest(model, data, path: np.ndarray, N: int) -> MidpointTrajectory:
    """A zero-duration phase at rest at the path's start (for a path without motion)."""
    n = model.nv
    s = np.linspace(0.0, 1.0, N + 1)[:, None]
    q = path[0][None, :] + s * (path[-1] - path[0])[None, :]
    q[-1] = path[-1]
    z = np.zeros((N, n))
    return MidpointTrajectory(np.array([0.0]), N, q, np.zeros((N + 1, n)), z,
                              rnea_rows(model, data, 0.5 * (q[1:] + q[:-1]), z, z))


def tune_velocity(
    model: pin.Model,
    path: np.ndarray,
    qd_max: np.ndarray,
    u_max: np.ndarray,
    objective: Objective = Objective(),
    settings: TimingSettings = TimingSettings(),
    friction: Friction | None = None,
    rate: TorqueRateLimit | None = None,
) -> TimingResult:
    """Convex velocity tuning of a piecewise-linear path, resting at every vertex.

    path: (V, n) vertices [rad]; qd_max, u_max: (n,) symmetric limits [rad/s], [Nm].
    friction: the drive model's joint friction (the rotor inertia is in the model's armature).
    rate: the drives' torque-rate limit (:mod:`ecomotion.torque_rate`), or None.
    Returns the resampled :class:`MidpointTrajectory` (one phase of
    ``settings.N`` intervals per kept piece) with its evaluation. Raises
    ValueError on bad input, :class:`ConvexSolveError` (a SolverError with the
    solver's ``status``) if a piece's cone program is not solved, SolverError if
    gravity alone exceeds the torque limit on the path.
    """
    t0 = time.perf_counter()
    path = np.asarray(path, float)
    n = model.nv
    if path.ndim != 2 or path.shape[1] != n:
        raise ValueError(f"path: expected shape (V, {n}), got {path.shape}")
    qd_max = np.asarray(qd_max, float).reshape(n)
    u_max = np.asarray(u_max, float).reshape(n)
    if np.any(~(qd_max > 0)) or np.any(~(u_max > 0)):
        raise ValueError("qd_max, u_max: must be positive")
    if settings.N < 2 or settings.K < 2 or settings.max_regrids < 1:
        raise ValueError(f"TimingSettings: need N >= 2, K >= 2 and max_regrids >= 1, got N={settings.N}, "
                         f"K={settings.K}, max_regrids={settings.max_regrids}")
    cost_weights(objective, n)
    data = model.createData()
    N = settings.N
    pieces = split_pieces(path, settings.min_piece_length)
    if not pieces:
        traj = _rest(model, data, path, N)
        return TimingResult(traj, evaluate(traj, objective, qd_max, u_max), 0.0, "optimal",
                            time.perf_counter() - t0, 0, 0, convex_objective=0.0, convex_energy_nm2s=0.0,
                            time_scale=(1.0,))
    pieces[-1] = (pieces[-1][0], path[-1])  # the last kept piece ends exactly at the path end
    friction = active(friction)
    grids = [piece_grid(model, qa, qb, settings.K, qd_max, data, friction=friction) for qa, qb in pieces]
    for gr in grids:
        r = static_torque_ratio(gr, u_max)
        if r > 1.0:
            what = "gravity torque alone" if friction is None else "gravity and Coulomb friction torque"
            raise SolverError(f"velocity tuning: {what} is {r:.3f} x u_max on the path; no feasible timing")
    sols: list[PieceSolution] = []
    phases, iterations, regrids, scales = [], 0, [], []
    for i, gr in enumerate(grids):
        try:
            sol, ph, its, nreg, lam = _tune_piece(model, data, gr, qd_max, u_max, objective, settings, friction,
                                                  rate)
        except ConvexSolveError as e:
            raise ConvexSolveError(e.status, f"velocity tuning: piece {i + 1} of {len(grids)}: {e}") from None
        sols.append(sol)
        phases.append(ph)
        iterations += its
        regrids.append(nreg)
        scales.append(lam)
    traj = MidpointTrajectory(
        np.concatenate([ph.h for ph in phases]), N,
        np.vstack([phases[0].q] + [ph.q[1:] for ph in phases[1:]]),
        np.vstack([phases[0].qd] + [ph.qd[1:] for ph in phases[1:]]),
        np.vstack([ph.qdd for ph in phases]),
        np.vstack([ph.u for ph in phases]),
    )
    statuses = [s.status for s in sols]
    assert all(st in CONVERGED for st in statuses)
    return TimingResult(
        trajectory=traj,
        evaluation=evaluate(traj, objective, qd_max, u_max),
        convex_duration_s=float(sum(s.duration_s for s in sols)),
        status="optimal" if all(st == "optimal" for st in statuses) else "acceptable",
        solve_time_s=time.perf_counter() - t0,
        grid_points=int(sum(s.grid.K + 1 for s in sols)),
        iterations=int(iterations),
        convex_objective=float(sum(s.objective for s in sols)),
        convex_energy_nm2s=float(sum(s.energy_nm2s for s in sols)),
        time_scale=tuple(scales),
        regrids=tuple(regrids),
        pieces=tuple(sols),
    )
