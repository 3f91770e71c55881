"""The convex solve of one piece: the Verscheure second-order cone program, solved by Clarabel.

Problem (Verscheure et al. 2009, "Time-optimal path tracking for robots: a
convex optimization approach"), on the grid of :mod:`.constraints`: the robot
rests at both ends of the piece (b_0 = b_K = 0); the variables are b_k = sdot^2
at the K - 1 interior nodes, y_k <= sqrt(b_k) and one epigraph variable r_k
per interval:

    minimise   sum_k 2 ds_k r_k / sqrt(b_scale)                     (= J)
    subject to y_k^2 <= beta_k                                      (rotated cone, y <= sqrt(b))
               r_k (y_k + y_{k+1}) >= 1 + w_k + |L tau_k|^2         (rotated cone)
               lo u_max <= tau <= hi u_max  at every interval's midpoint, start and end
               0 <= b_k <= b_max                                    (velocity limit)

in scaled variables beta = b / b_scale (b_scale: the peak of a bang-bang
profile at the smallest acceleration capacity), torques in units of u_max,
R = L^T L. The interval lasts dt_k = 2 ds_k / (sqrt(b_k) + sqrt(b_{k+1})), so the
objective is sum_k dt_k (1 + w_k + tau_k^T R tau_k) at the optimum, where
y = sqrt(b) because J decreases in every y_k. A rotated cone u v >= |z|^2 is
the second-order cone |(2 z, u - v)| <= u + v. Everything is convex, so an
interior-point solution is the global optimum of the discretised problem.

Further convex terms slot in as rows or cones of the same program: the drive
model's copper loss is a quadratic form in tau like R (another L); its
mechanical work per interval, tau_j d_j ds_k, is linear in b, so braking
clipped at 0 is a slack e_jk >= tau_j d_j ds_k, e_jk >= 0 (linear rows).

Statuses: ``optimal`` (Clarabel "Solved": duality gap and feasibility within
1e-7), ``acceptable`` (Clarabel "AlmostSolved": within its reduced tolerances,
duality gap 5e-5, feasibility 1e-4), else the failure in snake case
(``max_iterations``, ``numerical_error``, ``insufficient_progress``,
``infeasible``, ...), which raises :class:`ConvexSolveError` after one retry
with the other equilibration setting.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import clarabel
import numpy as np

from .constraints import PieceGrid, cost_weights, grid_cost, state_weights
from .rate import RateTerm, rate_rows
from .rows import CscMatrix, Rows
from .solution import CONVERGED, STATUS, ConvexSolveError, PieceSolution, status_name  # noqa: F401
from ..dynamics.objective import Objective

DEFAULT_CLARABEL = {
    "verbose": False,
    "max_threads": 1,
    "max_iter": 200,
    # the problem is scaled already; Clarabel's equilibration costs iterations here (measured)
    "equilibrate_enable": False,
    # 1e-7 (Clarabel: 1e-8) is 1e4 below the discretisation error and ends in "Solved"
    # where 1e-8 often ends in "AlmostSolved" by rounding (measured on 180 pieces)
    "tol_gap_abs": 1e-7,
    "tol_gap_rel": 1e-7,
    "tol_feas": 1e-7,
}
def _b_scale(grid: PieceGrid, u_max: np.ndarray) -> float:
    """Peak b of a bang-bang profile at the smallest acceleration capacity (capped by b_max)."""
    gmax = np.abs(grid.g).max(axis=0)
    mabs = np.abs(grid.m).max(axis=0)
    with np.errstate(divide="ignore", invalid="ignore"):
        cap = np.where((mabs > 0) & np.isfinite(u_max), (u_max - gmax) / mabs, np.inf)
    b_acc = float(np.min(cap))
    b = min(grid.b_max, b_acc) if b_acc > 0 else grid.b_max
    return b if np.isfinite(b) and b > 0 else 1.0


def _cost_factor(R: np.ndarray, uscale: np.ndarray) -> np.ndarray:
    """L (p, n) with L^T L = diag(uscale) R diag(uscale), p = rank."""
    ev, V = np.linalg.eigh(uscale[:, None] * R * uscale[None, :])
    keep = ev > 1e-14 * max(1.0, float(ev.max(initial=0.0)))
    return np.sqrt(ev[keep])[:, None] * V[:, keep].T


def _needed_rows(grid: PieceGrid, u_max: np.ndarray, lo: np.ndarray, hi: np.ndarray):
    """(need_hi, need_lo), each (F, K, n): the torque bounds not implied by the others.

    At an evaluation point tau_j = m_j a + c_j b + g_j (+ v_j sdot, viscous friction) with
    0 <= b <= b_max, so the bound of joint j alone gives
    |a| <= a_j = (|bound_j| u_j + |c_j| b_max + |g_j| + |v_j| sqrt(b_max)) / |m_j|;
    with a_bar = min_j a_j (from rows that are kept: the joint attaining it can
    reach beyond its own bound), the bound hi_i of joint i is implied when
    |m_i| a_bar + c_i b + g_i + v_i sdot < hi_i u_i for every 0 <= b <= b_max (lo alike).
    Dropping implied rows leaves the feasible set, hence the optimum, unchanged (with viscous
    friction: a row implied for the exact torque is dropped; the kept rows are the conservative
    ones of :func:`cone_program`, so the optimum stays feasible).
    """
    F, K = grid.rows.left.shape[:2]
    if not np.isfinite(grid.b_max):
        return np.ones(grid.rows.left.shape, bool), np.ones(grid.rows.left.shape, bool)
    m = np.stack([grid.m, grid.m_node[:-1], grid.m_node[1:]])
    c = np.stack([grid.c, grid.c_node[:-1], grid.c_node[1:]])
    g = grid.rows.const
    bmax = grid.b_max
    lim = np.maximum(np.abs(lo), np.abs(hi))[None] * u_max  # (1, K, n) largest |tau| allowed
    v = grid.rows.speed
    v_abs = 0.0 if v is None else np.abs(v) * math.sqrt(bmax)
    with np.errstate(divide="ignore", invalid="ignore"):
        a_j = np.where(np.abs(m) > 0, (lim + np.abs(c) * bmax + np.abs(g) + v_abs) / np.abs(m), np.inf)
    a_bar = np.min(a_j, axis=2, keepdims=True)  # (F, K, 1)
    span = np.abs(m) * a_bar
    c_hi, c_lo = np.maximum(c, 0.0) * bmax, np.minimum(c, 0.0) * bmax
    if v is not None:
        c_hi = c_hi + np.maximum(v, 0.0) * math.sqrt(bmax)
        c_lo = c_lo + np.minimum(v, 0.0) * math.sqrt(bmax)
    with np.errstate(invalid="ignore"):
        need_hi = ~(span + c_hi + g < hi[None] * u_max)  # strict: the joints attaining a_bar stay
        need_lo = ~(-span + c_lo + g > lo[None] * u_max)
    return need_hi, need_lo


@dataclass(frozen=True)
class ElectricalTerm:
    """The electrical part c_el E_el of the objective on a piece: weight [s/J], k_cu = 3 R / (k_g k_t)^2 per
    joint [W/(Nm)^2] and eta, the counted fraction of braking power (0: lost, 1: fully recovered)."""

    c_el: float
    copper: np.ndarray
    eta: float

    @classmethod
    def of(cls, objective: Objective) -> "ElectricalTerm | None":
        if not objective.electrical:
            return None
        m = objective.motors
        return cls(float(objective.c_el), np.asarray(m.copper_coefficient(), float), float(m.recovered_fraction()))


#: evaluation points of the families (midpoint, start, end) as weights on (b_k, b_{k+1})
_W_LEFT = np.array([0.5, 1.0, 0.0])
_W_RIGHT = np.array([0.5, 0.0, 1.0])


def _tangent_points(beta0: np.ndarray, K: int) -> tuple[np.ndarray, np.ndarray]:
    """(beta0 at the evaluation points (F, K), whether the point is a resting end (F, K)) of node values
    beta0 (K+1,) with beta0_0 = beta0_K = 0."""
    pts = _W_LEFT[:, None] * beta0[None, :-1] + _W_RIGHT[:, None] * beta0[None, 1:]
    rest = np.zeros((3, K), bool)
    rest[1, 0] = rest[2, K - 1] = True  # start of the first interval, end of the last: sdot = 0
    return pts, rest


def cone_program(grid: PieceGrid, u_max: np.ndarray, R: np.ndarray, w: np.ndarray, lo: np.ndarray,
                 hi: np.ndarray, b0: np.ndarray | None = None, electrical: ElectricalTerm | None = None,
                 rate: RateTerm | None = None) -> tuple:
    """(P, q, A, b, cones, b_scale, beta_max) of the piece's cone program in Clarabel's form
    min q^T x s.t. A x + s = b, s in cones; x = [beta_1..beta_{K-1}, y_1..y_{K-1}, r_0..r_{K-1}]
    and with ``electrical`` [q_kj, e_kj] (K n each, see the module docstring).

    b0 (K+1,) [1/s^2]: the tangent points of the viscous friction's bound sdot <= (b + b0) / (2 sqrt(b0))
    (needed when the grid has viscous friction; default: b_scale at every interior node).
    """
    K, n = grid.K, grid.d.size
    nb = K - 1
    uscale = np.where(np.isfinite(u_max), u_max, 1.0)
    b_scale = _b_scale(grid, u_max)
    beta_max = grid.b_max / b_scale
    rows = grid.rows
    left = rows.left * (b_scale / uscale)  # (F, K, n), torques in units of u_max per beta
    right = rows.right * (b_scale / uscale)
    const = rows.const / uscale
    F = left.shape[0]
    k = np.broadcast_to(np.arange(K)[None, :, None], left.shape).ravel()
    has_l, has_r = k >= 1, k <= K - 2  # beta_0 = beta_K = 0 are constants
    out = Rows()
    need_hi, need_lo = _needed_rows(grid, u_max, lo, hi)
    visc = rows.speed is not None
    if visc or rate is not None:
        beta0 = np.full(K + 1, 1.0) if b0 is None else np.asarray(b0, float) / b_scale
        beta0 = beta0.copy()
        beta0[0] = beta0[-1] = 0.0
    if visc:
        # viscous friction spd * sdot, sdot in units of sqrt(b_scale): bounded from above by the tangent
        # (b + b0) / (2 sqrt(b0)) (linear in beta), from below by the lifted y (sdot >= y), whichever keeps
        # the row conservative
        spd = rows.speed * (math.sqrt(b_scale) / uscale)
        pts, rest = _tangent_points(beta0, K)
        floor = 1e-9
        root = np.sqrt(np.maximum(pts, floor))[:, :, None]  # (F, K, 1)
        moving = ~rest[:, :, None]
        tan_l = np.where(moving, spd * _W_LEFT[:, None, None] / (2.0 * root), 0.0)
        tan_r = np.where(moving, spd * _W_RIGHT[:, None, None] / (2.0 * root), 0.0)
        tan_c = np.where(moving, spd * root / 2.0, 0.0)
        y_l = np.where(moving, spd * _W_LEFT[:, None, None], 0.0)
        y_r = np.where(moving, spd * _W_RIGHT[:, None, None], 0.0)
    # torque bounds, both sides, at every family's points (nonnegative cone)
    for sign, bound, need in ((1.0, hi, need_hi), (-1.0, lo, need_lo)):
        bnd = np.broadcast_to(np.asarray(bound, float)[None], (F, K, n)).ravel()
        keep = np.isfinite(bnd) & need.ravel()
        idx = np.nonzero(keep)[0]
        lv, rv, cv = left.ravel()[idx], right.ravel()[idx], const.ravel()[idx]
        if visc:
            up = (sign * spd).ravel()[idx] > 0  # the term grows the row: use the tangent (upper bound on sdot)
            lv = lv + np.where(up, tan_l.ravel()[idx], 0.0)
            rv = rv + np.where(up, tan_r.ravel()[idx], 0.0)
            cv = cv + np.where(up, tan_c.ravel()[idx], 0.0)
            yl = np.where(up, 0.0, y_l.ravel()[idx])  # else the lifted y (lower bound on sdot)
            yr = np.where(up, 0.0, y_r.ravel()[idx])
            scale = np.maximum.reduce([np.abs(lv) * has_l[idx], np.abs(rv) * has_r[idx],
                                       np.abs(yl) * has_l[idx], np.abs(yr) * has_r[idx]])
            unit = sign / np.maximum(scale, 1e-12)
        else:
            unit = sign / np.maximum(np.maximum(np.abs(lv) * has_l[idx], np.abs(rv) * has_r[idx]), 1e-12)  # unit rows
        first = out.block(unit * (bnd[idx] - cv))
        rid = first + np.arange(idx.size)
        kk = k[idx]
        out.entries(rid, kk - 1, unit * lv, has_l[idx])
        out.entries(rid, kk, unit * rv, has_r[idx])
        if visc:
            out.entries(rid, nb + kk - 1, unit * yl, has_l[idx] & (yl != 0))
            out.entries(rid, nb + kk, unit * yr, has_r[idx] & (yr != 0))
    if rate is not None:
        rate_rows(out, grid, rate, uscale, b_scale, beta0)
    if np.isfinite(beta_max):
        first = out.block(np.full(nb, beta_max))
        out.entries(first + np.arange(nb), np.arange(nb), np.ones(nb))
    # the objective's midpoint torque, affine in beta (viscous friction by its tangent, exact at b0)
    obj_l, obj_r, obj_c = left[0], right[0], const[0]
    if visc:
        obj_l, obj_r, obj_c = obj_l + tan_l[0], obj_r + tan_r[0], obj_c + tan_c[0]
    kk = np.arange(K)
    nx = 2 * nb + K
    if electrical is not None:
        # per interval and joint: copper epigraph qc (K n), energy slack e (K n), both times c_el [s]
        qc0, e0 = nx, nx + K * n
        nx += 2 * K * n
        kj = np.arange(K * n).reshape(K, n)
        omega = electrical.c_el * uscale[None, :] * grid.d[None, :] * grid.ds[:, None]  # work per unit torque
        etas = [1.0] + ([electrical.eta] if 0.0 < electrical.eta < 1.0 else [])
        for eta in etas:  # e >= eta (W + qc)
            first = out.block((-eta * omega * obj_c).ravel())
            rid = first + kj
            for coef, col, ok in ((obj_l, kk - 1, kk >= 1), (obj_r, kk, kk <= K - 2)):
                out.entries(rid, np.broadcast_to(col[:, None], (K, n)), eta * omega * coef,
                            np.broadcast_to(ok[:, None], (K, n)))
            out.entries(rid, qc0 + kj, np.full((K, n), eta))
            out.entries(rid, e0 + kj, -np.ones((K, n)))
        if electrical.eta == 0.0:  # e >= 0: braking power is lost
            first = out.block(np.zeros(K * n))
            out.entries(first + kj, e0 + kj, -np.ones((K, n)))
    n_lin = out.m
    # y_k^2 <= beta_k: s = (beta + 1, beta - 1, 2 y) in SOC(3)
    first = out.block(np.tile([1.0, -1.0, 0.0], nb))
    i = np.arange(nb)
    out.entries(first + 3 * i, i, -np.ones(nb))
    out.entries(first + 3 * i + 1, i, -np.ones(nb))
    out.entries(first + 3 * i + 2, nb + i, np.full(nb, -2.0))
    # r_k sigma_k >= 1 + w_k + |L tau_k|^2, sigma_k = y_k + y_{k+1}: s = (r + sigma, r - sigma, 2 sqrt(1 + w), 2 L tau)
    L = _cost_factor(R, uscale)
    p = L.shape[0]
    d = 3 + p
    rhs = np.zeros((K, d))
    rhs[:, 2] = 2.0 * np.sqrt(1.0 + w)
    if p:
        rhs[:, 3:] = 2.0 * obj_c @ L.T
    first = out.block(rhs)
    base = first + d * kk
    r_col = 2 * nb + kk
    out.entries(base, r_col, -np.ones(K))
    out.entries(base + 1, r_col, -np.ones(K))
    for y_node, ok in ((kk, kk >= 1), (kk + 1, kk + 1 <= K - 1)):  # y_k, y_{k+1}
        col = nb + y_node - 1
        out.entries(base, col, -np.ones(K), ok)
        out.entries(base + 1, col, np.ones(K), ok)
    if p:
        rid = base[:, None] + 3 + np.arange(p)[None, :]
        for coef, col, ok in ((obj_l, kk - 1, kk >= 1), (obj_r, kk, kk <= K - 2)):
            vals = -2.0 * coef @ L.T  # (K, p)
            out.entries(rid, np.broadcast_to(col[:, None], (K, p)), vals, np.broadcast_to(ok[:, None], (K, p)))
    cones = [clarabel.NonnegativeConeT(n_lin)] + [clarabel.SecondOrderConeT(3)] * nb \
        + [clarabel.SecondOrderConeT(d)] * K
    if electrical is not None:
        # copper: qc_kj sigma_k >= a_kj^2 tau_kj^2, a = sqrt(2 c_el k_cu ds / sqrt(b_scale)) u_scale:
        # s = (qc + sigma, qc - sigma, 2 a tau) in SOC(3)
        a = np.sqrt(2.0 * electrical.c_el * electrical.copper[None, :] * grid.ds[:, None]
                    / math.sqrt(b_scale)) * uscale[None, :]  # (K, n)
        first = out.block(np.stack([np.zeros((K, n)), np.zeros((K, n)), 2.0 * a * obj_c], axis=2))
        base = first + 3 * kj  # (K, n)
        out.entries(base, qc0 + kj, -np.ones((K, n)))
        out.entries(base + 1, qc0 + kj, -np.ones((K, n)))
        for y_node, ok in ((kk, kk >= 1), (kk + 1, kk + 1 <= K - 1)):
            col = np.broadcast_to((nb + y_node - 1)[:, None], (K, n))
            okb = np.broadcast_to(ok[:, None], (K, n))
            out.entries(base, col, -np.ones((K, n)), okb)
            out.entries(base + 1, col, np.ones((K, n)), okb)
        for coef, col, ok in ((obj_l, kk - 1, kk >= 1), (obj_r, kk, kk <= K - 2)):
            out.entries(base + 2, np.broadcast_to(col[:, None], (K, n)), -2.0 * a * coef,
                        np.broadcast_to(ok[:, None], (K, n)))
        cones += [clarabel.SecondOrderConeT(3)] * (K * n)
    A, b = out.matrix(nx)
    q = np.zeros(nx)
    q[2 * nb:2 * nb + K] = 2.0 * grid.ds / math.sqrt(b_scale)
    if electrical is not None:
        q[e0:] = 1.0
    return CscMatrix.zeros(nx, nx), q, A, b, cones, b_scale, beta_max


def _settings(options: dict) -> clarabel.DefaultSettings:
    s = clarabel.DefaultSettings()
    for key, value in options.items():
        if not hasattr(s, key):
            raise ValueError(f"TimingSettings.clarabel: unknown Clarabel setting {key!r}")
        setattr(s, key, value)
    return s


#: the tangent iteration (viscous friction, the torque-rate rows) is a descent: every solve's profile meets the
#: exact limits, and the last profile is a point of the next program. It stops at the first solve that lowers
#: the objective of the exact torques by no more than SCP_TOL relative (measured on stud_welding's 176 approach
#: pieces: after the second or third solve, J wanders by 1e-6 to 1e-4 relative from solve to solve, the rows'
#: feasibility tolerance amplified where the rate rows hold the time-optimal profile, and never settles) or
#: moves sqrt(b) by less than SCP_TOL of the speed scale sqrt(b_scale) at every node, and keeps the best
#: profile it found. After SCP_MAX_ITERATIONS solves that still descend the piece is ``acceptable``, not
#: ``optimal``.
SCP_TOL = 1e-7
SCP_MAX_ITERATIONS = 20


def _solve_once(grid, u_max, R, w, lo, hi, b0, electrical, opts, rate=None):
    """One cone program: (profile b (K+1,), Clarabel's status, our status, iterations)."""
    K = grid.K
    P, q, A, b, cones, b_scale, beta_max = cone_program(grid, u_max, R, w, lo, hi, b0, electrical, rate)
    iterations = 0
    for attempt in (opts, {**opts, "equilibrate_enable": not opts["equilibrate_enable"]}):
        sol = clarabel.DefaultSolver(P, q, A, b, cones, _settings(attempt)).solve()
        iterations += int(sol.iterations)
        raw = str(sol.status)
        status = status_name(raw)
        if status in CONVERGED:
            break
    if status not in CONVERGED:
        raise ConvexSolveError(status, f"convex solve: Clarabel stopped with '{raw}' after {iterations} "
                                       f"iterations on a piece of length {grid.length:.3g} rad")
    x = np.asarray(sol.x)
    beta = np.clip(x[: K - 1], 0.0, beta_max)
    if not np.all(np.isfinite(beta)) or beta.min(initial=1.0) <= 0.0:
        raise ConvexSolveError("numerical_error", f"convex solve: Clarabel reported '{raw}' but the profile "
                                                  f"has no positive speed on a piece of length {grid.length:.3g} rad")
    return np.concatenate([[0.0], beta * b_scale, [0.0]]), raw, status, iterations, b_scale


#: a rate-limited solve whose linearisation point leaves no feasible profile is repeated from this
#: fraction of it (a slower profile: its time gaps, and so the room for torque changes, are longer)
RATE_BACKOFF = 0.25
RATE_BACKOFF_TRIES = 6


def solve_piece(grid: PieceGrid, u_max: np.ndarray, objective: Objective, bounds=None,
                options: dict | None = None, b0: np.ndarray | None = None,
                rate: RateTerm | None = None) -> PieceSolution:
    """Solve the cone program of one piece (see the module docstring).

    bounds: (lo, hi), each (K, n), torque bounds per interval and joint as
    fractions of u_max, applied at the midpoint, start and end of the interval
    (default -/+1). options: Clarabel settings overriding :data:`DEFAULT_CLARABEL`.
    b0 (K+1,): with viscous friction or a rate limit, the first tangent points (e.g. the profile of
    the previous grid at these nodes); default: with a rate limit the solution without it, else
    b_scale at every interior node. The tangent iteration then repeats the solve at the last profile
    until it no longer descends (:data:`SCP_TOL`) and keeps the best profile; every solve's profile meets
    the exact limits (the rows are inner approximations, exact at their tangent points). ``rate``: the torque-rate limit
    (:class:`RateTerm`). Raises :class:`ConvexSolveError` if a solve neither converges nor does so
    after a retry with the other equilibration setting.
    """
    t0 = time.perf_counter()
    K, n = grid.K, grid.d.size
    u_max = np.asarray(u_max, float)
    R, Qqq = cost_weights(objective, n)
    if bounds is None:
        hi = np.tile(np.where(np.isfinite(u_max), 1.0, np.inf), (K, 1))
        lo = -hi
    else:
        lo, hi = (np.asarray(x, float) for x in bounds)
    opts = {**DEFAULT_CLARABEL, **(options or {})}
    electrical = ElectricalTerm.of(objective)
    w = state_weights(grid, Qqq)
    iterations, solves = 0, 0

    def solve(tangents, with_rate):
        nonlocal iterations, solves
        use = rate if with_rate else None
        point = tangents
        for attempt in range(RATE_BACKOFF_TRIES if use is not None else 1):
            try:
                bb, raw, status, its, b_scale = _solve_once(grid, u_max, R, w, lo, hi, point, electrical, opts, use)
                iterations += its
                solves += 1
                return bb, raw, status, b_scale
            except ConvexSolveError:
                if use is None or point is None or attempt == RATE_BACKOFF_TRIES - 1:
                    raise
                point = np.asarray(point, float) * RATE_BACKOFF
        raise AssertionError("unreachable")

    if rate is not None and b0 is None:  # the first tangent points: the profile without the rate rows
        b0 = solve(None, False)[0]
    bb, raw, status, b_scale = solve(b0, True)
    duration, J, E = grid_cost(grid, bb, objective)
    if grid.rows.speed is not None or rate is not None:  # sequential tangents: convex and conservative
        best, still = (bb, raw, status, duration, J, E), False
        while solves < SCP_MAX_ITERATIONS:  # on from here only after a descent: the last profile is the best
            b_prev, J_prev = bb, J
            bb, raw, status, b_scale = solve(b_prev, True)
            duration, J, E = grid_cost(grid, bb, objective)
            if J < J_prev:
                best = (bb, raw, status, duration, J, E)
            still = J >= J_prev - SCP_TOL * abs(J_prev) or \
                np.max(np.abs(np.sqrt(bb) - np.sqrt(b_prev))) <= SCP_TOL * math.sqrt(b_scale)
            if still:
                break
        bb, raw, status, duration, J, E = best
        if not still:  # the cap, while every solve still lowered J: not shown to be the optimum
            status = "acceptable"
    return PieceSolution(grid, bb, duration, J, E, status, raw, iterations, (lo, hi), time.perf_counter() - t0,
                         solves)
