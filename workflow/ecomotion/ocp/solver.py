"""The solver object of the discrete problem: one nlpsol (IPOPT or SQP), built once, called with new bounds.

:class:`OcpSolver` wraps a :class:`~.transcription.Transcription`: it knows
the variable layout, turns a :class:`MidpointTrajectory` into x0 and back,
builds the bounds of a solve (joint limits, rest at both ends, a per-node
position box, per-interval torque bounds, the linearised clearance rows and
the 1-norm trust region) and returns an :class:`~.solution.OcpSolution`.

Methods (``method=``):

* ``"ipopt"`` (default): IPOPT with the exact Hessian of the Lagrangian and
  MUMPS; a second nlpsol over the same functions carries IPOPT's warm-start
  options and is used when a :class:`WarmStart` is passed.
* ``"sqp"``: casadi's ``sqpmethod`` with the exact Hessian (regularised to
  convexity) and a sparse QP solver (``qpsol``, default ``"osqp"``), warm
  started from the previous primal-dual point.

Both consume the same structured derivatives. :meth:`save` and :meth:`load`
keep a solver on disk (casadi serialisation), see :mod:`.cache`.
"""

from __future__ import annotations

import json
import os
import pathlib
import tempfile
import time

import casadi as ca
import numpy as np

from ..dynamics.objective import Objective
from ..dynamics.trajectory import MidpointTrajectory
from .kernels import compiled
from .layout import offsets, param_offsets, row_offsets
from .problem import OcpProblem
from .solution import CONVERGED_STATUSES, INCONSISTENT_BOUNDS, OcpSolution, WarmStart
from .transcription import Transcription, transcribe

#: IPOPT options of every solve (overridden by the ``options`` argument).
IPOPT_OPTIONS = {
    "print_level": 0, "sb": "yes", "tol": 1e-8, "constr_viol_tol": 1e-9, "acceptable_constr_viol_tol": 1e-6,
    "max_iter": 500, "linear_solver": "mumps",
    # MUMPS's ordering: approximate minimum degree, not its automatic choice (7); and the barrier parameter of
    # a cold solve (IPOPT's 0.1), whose start is a verified motion. Both measured on stud_welding's 23 segments
    # at two weights: the same optima in about half the solve time (docs/steps.md, "MUMPS's ordering")
    "mumps_pivot_order": 0, "mu_init": 1e-3,
}

#: IPOPT options added for warm-started solves. Pushes of 1e-9 keep an unchanged
#: problem at 0-1 iterations; mu_init 1e-5 was among the best for changed boxes.
IPOPT_WARM = {
    "warm_start_init_point": "yes",
    "mu_init": 1e-5,
    "warm_start_bound_push": 1e-9,
    "warm_start_bound_frac": 1e-9,
    "warm_start_slack_bound_push": 1e-9,
    "warm_start_slack_bound_frac": 1e-9,
    "warm_start_mult_bound_push": 1e-9,
}

#: sqpmethod options (overridden by ``options``; ``qpsol`` and ``qpsol_options`` select the QP solver).
SQP_OPTIONS = {
    "qpsol": "osqp",
    "qpsol_options": {"error_on_fail": False, "osqp": {"verbose": False, "eps_abs": 1e-9, "eps_rel": 1e-9,
                                                       "max_iter": 20000, "polish": True}},
    "hessian_approximation": "exact",
    "convexify_strategy": "regularize",
    "max_iter": 100,
    "tol_pr": 1e-9,
    "tol_du": 1e-7,
    "print_header": False,
    "print_iteration": False,
    "print_status": False,
}

#: tolerance [rad] below which a crossed node box (lb > ub) is treated as a fixed position
_BOUND_SLACK = 1e-9
_FORMAT = "ecomotion-ocp-2"

#: inner nodes keep this distance from the joint limits [rad] (0.057 deg), so that the quadratic motion
#: between two nodes does not pass a limit that both keep (measured overshoots: up to 2e-4 rad)
POSITION_MARGIN_RAD = 1e-3

class OcpSolver:
    """One nlpsol of an :class:`OcpProblem`, built once, solved often (see the module docstring).

    f_id: casadi Function (q, qd, qdd) -> tau (n x 1 each), e.g.
    :func:`ecomotion.dynamics.symbolic.inverse_dynamics`. Not needed by :meth:`load`.
    kernel_cache: a folder for the compiled per-instance kernels (:mod:`.kernels`); None:
    interpreted kernels (same values, slower).
    """

    def __init__(self, problem: OcpProblem, f_id: ca.Function, method: str = "ipopt",
                 options: dict | None = None, kernel_cache: str | pathlib.Path | None = None):
        if method not in ("ipopt", "sqp"):
            raise ValueError(f"OcpSolver: method 'ipopt' or 'sqp', got {method!r}")
        t0 = time.perf_counter()
        tr = transcribe(problem, f_id, (lambda F: compiled(F, kernel_cache)) if kernel_cache else None)
        self._setup(problem, method, options)
        self._cold, self._warm = self._build(tr)
        self.build_time_s = time.perf_counter() - t0
        self.loaded = False

    def _setup(self, problem: OcpProblem, method: str, options: dict | None):
        self.problem = problem
        self.method = method
        base = IPOPT_OPTIONS if method == "ipopt" else SQP_OPTIONS
        self.options = {**base, **(options or {})}
        if method == "sqp" and self.options["qpsol"] != base["qpsol"] and "qpsol_options" not in (options or {}):
            self.options["qpsol_options"] = {"error_on_fail": False,  # the defaults are OSQP's
                                             **({"print_iter": False, "print_header": False, "print_info": False}
                                                if self.options["qpsol"] == "qrqp" else {})}
        pb = problem
        self.n, self.P, self.N, self.M = pb.n, pb.P, pb.N, pb.M
        self._off, self._poff, self._roff = offsets(pb), param_offsets(pb), row_offsets(pb)
        self.nx, self.np, self.ng = self._off["nx"], self._poff["np"], self._roff["ng"]
        self._init_bounds()

    def _build(self, tr: Transcription):
        deriv = tr.nlpsol_options(self.method)
        common = {"print_time": False, "error_on_fail": False}
        if self.method == "ipopt":
            cold = ca.nlpsol("ocp", "ipopt", tr.nlp, {**common, **deriv, "ipopt": dict(self.options)})
            wopts = {**common, "ipopt": {**self.options, **IPOPT_WARM},
                     "grad_f": cold.get_function("nlp_grad_f"), "jac_g": cold.get_function("nlp_jac_g"),
                     "hess_lag": cold.get_function("nlp_hess_l")}
            warm = ca.nlpsol("ocp_warm", "ipopt", cold.oracle(), wopts)
            return cold, warm
        cold = ca.nlpsol("ocp", "sqpmethod", tr.nlp, {**common, **deriv, **self.options})
        return cold, cold

    # ------------------------------------------------------------------ layout

    def _init_bounds(self):
        pb, n, M = self.problem, self.n, self.M
        o = self._off
        lbx, ubx = np.empty(self.nx), np.empty(self.nx)
        self._put(lbx, "q", np.tile(pb.q_lower, (M + 1, 1)))
        self._put(ubx, "q", np.tile(pb.q_upper, (M + 1, 1)))
        vb = np.tile(pb.qd_max, (M + 1, 1))
        vb[0] = vb[-1] = 0.0
        self._put(lbx, "qd", -vb)
        self._put(ubx, "qd", vb)
        self._put(lbx, "qdd", np.full((M, n), -np.inf))
        self._put(ubx, "qdd", np.full((M, n), np.inf))
        self._put(lbx, "w", -np.ones((M, n)))
        self._put(ubx, "w", np.ones((M, n)))
        P = self.P
        lbx[o["ts"]:o["ts"] + P], ubx[o["ts"]:o["ts"] + P] = 0.0, np.inf
        ubx[o["ts"]] = 0.0
        lbx[o["tf"]:o["tf"] + P], ubx[o["tf"]:o["tf"] + P] = 0.0, np.inf
        lbx[o["h"]:o["h"] + P], ubx[o["h"]:o["h"] + P] = pb.h_min, pb.h_max
        if pb.l1_trust_region:
            self._put(lbx, "s", np.zeros((M + 1, n)))
            self._put(ubx, "s", np.full((M + 1, n), np.inf))
        if pb.electrical:  # energy slacks: e >= 0 when braking power is lost, else free (rows e >= eta P)
            self._put(lbx, "e", np.full((M, n), 0.0 if pb.recovery == 0.0 else -np.inf))
            self._put(ubx, "e", np.full((M, n), np.inf))
        if pb.travel_cost:
            self._put(lbx, "d", np.zeros((M, n)))
            self._put(ubx, "d", np.full((M, n), np.inf))
        self._lbx, self._ubx = lbx, ubx

    def _put(self, x: np.ndarray, key: str, rows: np.ndarray):
        o = self._off[key]
        rows = np.asarray(rows, float)
        x[o:o + rows.size] = rows.ravel()

    def _get(self, x: np.ndarray, key: str, nrows: int) -> np.ndarray:
        o = self._off[key]
        return x[o:o + nrows * self.n].reshape(nrows, self.n)

    def parameters(self, objective: Objective, collision_rows: np.ndarray | None = None,
                   l1_weights: np.ndarray | None = None, qdd_weights: np.ndarray | None = None,
                   travel_weights: np.ndarray | None = None) -> np.ndarray:
        """p = [vec(R); vec(Q); Wa; c_el; Wt; A; W1] of a solve."""
        pb, n, M = self.problem, self.n, self.M
        p = np.zeros(self.np)
        po = self._poff
        R = np.asarray(objective.R_matrix(n), float)
        if R.shape != (n, n):
            raise ValueError(f"objective.R: expected ({n}, {n}), got {R.shape}")
        p[po["R"]:po["R"] + n * n] = R.ravel(order="F")
        if objective.Q is not None:
            Q = np.asarray(objective.Q, float)
            if Q.shape != (2 * n, 2 * n):
                raise ValueError(f"objective.Q: expected ({2 * n}, {2 * n}), got {Q.shape}")
            if pb.state_cost:
                p[po["Q"]:po["Q"] + 4 * n * n] = Q.ravel(order="F")
            elif np.any(Q != 0.0):
                raise ValueError("objective.Q is nonzero but this problem has state_cost=False")
        if pb.acceleration_cost and qdd_weights is not None:
            p[po["Wa"]:po["Wa"] + n] = np.asarray(qdd_weights, float).reshape(n)
        if pb.electrical:
            p[po["cel"]] = float(objective.c_el)
        elif objective.electrical:
            raise ValueError("objective has an electrical term (c_el > 0) but this problem has electrical=False")
        if pb.travel_cost and travel_weights is not None:
            p[po["Wt"]:po["Wt"] + n] = np.asarray(travel_weights, float).reshape(n)
        K = pb.collision_slots
        if K and collision_rows is not None:
            A = np.asarray(collision_rows, float)
            if A.shape != (M + 1, K, n):
                raise ValueError(f"collision_rows: expected shape {(M + 1, K, n)}, got {A.shape}")
            p[po["A"]:po["A"] + A.size] = A.ravel()
        if pb.l1_trust_region and l1_weights is not None:
            W = np.asarray(l1_weights, float)
            p[po["W1"]:po["W1"] + W.size] = W.ravel()
        return p

    def initial_point(self, init: MidpointTrajectory) -> np.ndarray:
        """x0 of a trajectory (P phases of N intervals, n joints)."""
        pb = self.problem
        if init.n_phases != self.P or init.N != self.N or init.n_joints != self.n:
            raise ValueError(f"init: expected P={self.P}, N={self.N}, n={self.n}, got "
                             f"P={init.n_phases}, N={init.N}, n={init.n_joints}")
        x = np.zeros(self.nx)
        self._put(x, "q", init.q)
        self._put(x, "qd", init.qd)
        self._put(x, "qdd", init.qdd)
        self._put(x, "w", init.u / pb.u_max)
        h = np.clip(np.asarray(init.h, float), pb.h_min, pb.h_max)
        t = np.concatenate([[0.0], np.cumsum(self.N * h)])
        o = self._off
        x[o["ts"]:o["ts"] + self.P] = t[:-1]
        x[o["tf"]:o["tf"] + self.P] = t[1:]
        x[o["h"]:o["h"] + self.P] = h
        if pb.electrical:  # the slacks at their values e = max(P, eta P)
            _, vm = init.midpoint_state()
            P = (init.u * vm + pb.copper * init.u**2) / (pb.u_max * pb.qd_max)
            self._put(x, "e", np.maximum(P, pb.recovery * P))
        if pb.travel_cost:  # the travel slacks at their values |q_{i+1} - q_i|
            self._put(x, "d", np.abs(np.diff(init.q, axis=0)))
        return x

    def bounds(self, q_lb, q_ub, torque_lb=None, torque_ub=None, qd_lb=None, qd_ub=None) -> tuple[np.ndarray, np.ndarray]:
        """lbx, ubx for per-node position boxes (M+1, n) [rad] intersected with the joint limits,
        optional per-midpoint torque bounds (M, n) as fractions of u_max (default -1, 1) and optional
        per-node velocity bounds (M+1, n) [rad/s] within the velocity limits."""
        shape = (self.M + 1, self.n)
        q_lb, q_ub = np.asarray(q_lb, float), np.asarray(q_ub, float)
        if q_lb.shape != shape or q_ub.shape != shape:
            raise ValueError(f"q_lb, q_ub: expected shape {shape}, got {q_lb.shape}, {q_ub.shape}")
        if np.isnan(q_lb).any() or np.isnan(q_ub).any():
            raise ValueError("q_lb, q_ub: NaN")
        pb = self.problem
        # Between two nodes q is quadratic in time and can pass a joint limit that both nodes keep
        # (where the velocity turns inside the interval): inner nodes keep POSITION_MARGIN_RAD from
        # the limits, or stay where the box's centre (the current iterate) already is.
        centre = 0.5 * (q_lb + q_ub)
        low = np.tile(pb.q_lower, (self.M + 1, 1))
        up = np.tile(pb.q_upper, (self.M + 1, 1))
        inner = np.s_[1:-1]
        low[inner] = np.minimum(low[inner] + POSITION_MARGIN_RAD, np.maximum(centre[inner], low[inner]))
        up[inner] = np.maximum(up[inner] - POSITION_MARGIN_RAD, np.minimum(centre[inner], up[inner]))
        lo, hi = np.maximum(q_lb, low), np.minimum(q_ub, up)
        crossed = (lo > hi) & (lo - hi <= _BOUND_SLACK)
        mid = 0.5 * (lo + hi)
        lo, hi = np.where(crossed, mid, lo), np.where(crossed, mid, hi)
        lbx, ubx = self._lbx.copy(), self._ubx.copy()
        self._put(lbx, "q", lo)
        self._put(ubx, "q", hi)
        if torque_lb is not None:
            self._put(lbx, "w", torque_lb)
        if torque_ub is not None:
            self._put(ubx, "w", torque_ub)
        if qd_lb is not None:
            self._put(lbx, "qd", np.maximum(self._get(lbx, "qd", self.M + 1), qd_lb))
        if qd_ub is not None:
            self._put(ubx, "qd", np.minimum(self._get(ubx, "qd", self.M + 1), qd_ub))
        return lbx, ubx

    def constraint_bounds(self, collision_lb: np.ndarray | None = None, end_lb=None, end_ub=None,
                          l1_center: np.ndarray | None = None, l1_radius: np.ndarray | None = None,
                          rate_holds=None):
        """lbg, ubg: dynamics and time rows = 0; end torques in [end_lb, end_ub] (default [-1, 1],
        fractions of u_max, shape (M, 2, n)); collision rows >= collision_lb ((M+1, K), default
        -inf: unused); the 1-norm rows around l1_center ((M+1, n)) with radius l1_radius ((M+1,));
        the torque-rate rows <= 0, their two end rows against the holding torques ``rate_holds``
        = (g(q_0), g(q_M)) [Nm] (default zero)."""
        pb, n, M = self.problem, self.n, self.M
        ro = self._roff
        lbg, ubg = np.zeros(self.ng), np.zeros(self.ng)
        if pb.end_torques:
            sl = slice(ro["ends"], ro["col"])
            lbg[sl] = -1.0 if end_lb is None else np.asarray(end_lb, float).ravel()
            ubg[sl] = 1.0 if end_ub is None else np.asarray(end_ub, float).ravel()
        K = pb.collision_slots
        if K:
            sl = slice(ro["col"], ro["l1"])
            lbg[sl] = -np.inf if collision_lb is None else np.asarray(collision_lb, float).reshape(M + 1, K).ravel()
            ubg[sl] = np.inf
        if pb.l1_trust_region:
            c = np.zeros((M + 1, n)) if l1_center is None else np.asarray(l1_center, float)
            r = np.full(M + 1, np.inf) if l1_radius is None else np.asarray(l1_radius, float)
            lbg[ro["l1"]:ro["el"]] = np.hstack([-c, c, np.full((M + 1, 1), -np.inf)]).ravel()
            ubg[ro["l1"]:ro["el"]] = np.hstack([np.full((M + 1, 2 * n), np.inf), r[:, None]]).ravel()
        if pb.electrical:  # e - eta P / P_max >= 0
            ubg[ro["el"]:ro["tv"]] = np.inf
        if pb.travel_cost:  # d -/+ (q_{i+1} - q_i) >= 0
            ubg[ro["tv"]:ro["rate"]] = np.inf
        if pb.ramp_time is not None:
            lbg[ro["rate"]:ro["ng"]] = -np.inf
            ha, hb = (np.zeros(n), np.zeros(n)) if rate_holds is None else (np.asarray(x, float) for x in rate_holds)
            scale = pb.ramp_time / pb.u_max  # 1 / rho
            ubg[ro["ng"] - 4 * n:ro["ng"]] = np.concatenate([ha * scale, -ha * scale, hb * scale, -hb * scale])
        return lbg, ubg

    def l1_radius_rows(self) -> np.ndarray:
        """Indices in g of the 1-norm trust region's radius rows (one per node)."""
        if not self.problem.l1_trust_region:
            return np.zeros(0, int)
        n = self.n
        return self._roff["l1"] + (2 * n + 1) * np.arange(self.M + 1) + 2 * n

    def trajectory(self, x: np.ndarray) -> MidpointTrajectory:
        """The midpoint trajectory of a primal point x."""
        M, o = self.M, self._off
        return MidpointTrajectory(
            h=np.array(x[o["h"]:o["h"] + self.P]), N=self.N,
            q=self._get(x, "q", M + 1).copy(), qd=self._get(x, "qd", M + 1).copy(),
            qdd=self._get(x, "qdd", M).copy(), u=self._get(x, "w", M) * self.problem.u_max)

    def evaluate_constraints(self, x: np.ndarray, p: np.ndarray) -> tuple[float, np.ndarray]:
        f, g = self._cold.oracle()(x, p)
        return float(f), np.array(g).ravel()

    # ------------------------------------------------------------------ solve

    def solve(self, init: MidpointTrajectory, q_lb, q_ub, objective: Objective = Objective(),
              warm: WarmStart | None = None, *, torque_lb=None, torque_ub=None, collision_rows=None,
              collision_lb=None, end_lb=None, end_ub=None, l1_weights=None, l1_center=None,
              l1_radius=None, qdd_weights=None, travel_weights=None, rate_holds=None, qd_lb=None,
              qd_ub=None) -> OcpSolution:
        """Solve with per-node position boxes q_lb, q_ub ((M + 1, n) [rad]) and the optional rows
        (see :meth:`bounds`, :meth:`constraint_bounds`, :meth:`parameters`).

        init: initial guess (also the source of x0's times); with ``warm`` the primal-dual
        point comes from it and the warm-start options are used.
        """
        p = self.parameters(objective, collision_rows, l1_weights, qdd_weights, travel_weights)
        x0 = self.initial_point(init)
        if self.problem.l1_trust_region and l1_center is not None:
            self._put(x0, "s", np.abs(init.q - np.asarray(l1_center, float)))
        lbx, ubx = self.bounds(q_lb, q_ub, torque_lb, torque_ub, qd_lb, qd_ub)
        lbg, ubg = self.constraint_bounds(collision_lb, end_lb, end_ub, l1_center, l1_radius, rate_holds)
        if np.any(lbx > ubx):
            return OcpSolution(init, float("nan"), False, INCONSISTENT_BOUNDS, 0, 0.0, None,
                               float(np.max(lbx - ubx)))
        args = dict(x0=np.clip(x0, lbx, ubx), p=p, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
        solver = self._cold
        if warm is not None:
            if warm.x.size != self.nx or warm.lam_x.size != self.nx or warm.lam_g.size != self.ng:
                raise ValueError(f"warm: expected x, lam_x of {self.nx} and lam_g of {self.ng} values, got "
                                 f"{warm.x.size}, {warm.lam_x.size}, {warm.lam_g.size}")
            args.update(x0=warm.x, lam_x0=warm.lam_x, lam_g0=warm.lam_g)
            solver = self._warm
        t0 = time.perf_counter()
        try:
            res = solver(**args)
        except RuntimeError as exc:  # e.g. NaN in a function evaluation
            return OcpSolution(init, float("nan"), False, f"Exception: {exc}", 0, time.perf_counter() - t0,
                               None, float("nan"))
        dt = time.perf_counter() - t0
        stats = solver.stats()
        status = str(stats.get("return_status", "unknown"))
        x = np.array(res["x"]).ravel()
        lam_g = np.array(res["lam_g"]).ravel()
        warm_out = WarmStart(x, np.array(res["lam_x"]).ravel(), lam_g)
        # return the point projected onto the variable bounds (limits and boxes then hold exactly)
        xc = self._projected(x, lbx, ubx)
        f, g = self.evaluate_constraints(xc, p)
        viol = float(np.max(np.maximum(lbg - g, g - ubg), initial=0.0))
        return OcpSolution(self.trajectory(xc), f, status in CONVERGED_STATUSES, status,
                           int(stats.get("iter_count", 0)), dt, warm_out, viol, lam_g)

    def _projected(self, x: np.ndarray, lbx: np.ndarray, ubx: np.ndarray) -> np.ndarray:
        """x clipped to the bounds, and the accelerations of the intervals whose end velocities the clip
        moved taken again from them, qdd_i = (qd_{i+1} - qd_i) / h, and those of a phase whose time step it
        moved: IPOPT keeps a bound only to within its relaxation (1e-8 of max(1, |bound|)), so at a
        velocity bound of 0 (the wrist's direction bounds) or a time step at h_min = 1e-4 s the clip alone
        would leave the velocity equations off by that much."""
        xc = np.clip(x, lbx, ubx)
        M, N = self.M, self.problem.N
        qd_moved = self._get(xc, "qd", M + 1) != self._get(x, "qd", M + 1)
        o = self._off["h"]
        phase = o + np.arange(M) // N
        h_moved = (xc[phase] != x[phase])[:, None]  # a time step clipped at h_min moves its phase's intervals
        redo = qd_moved[:-1] | qd_moved[1:] | h_moved
        if not redo.any():
            return xc
        qd = self._get(xc, "qd", M + 1)
        qdd = self._get(xc, "qdd", M).copy()
        h = xc[phase][:, None]
        qdd[redo] = np.broadcast_to((qd[1:] - qd[:-1]) / h, qdd.shape)[redo]
        self._put(xc, "qdd", qdd)
        return xc

    # ------------------------------------------------------------------ persistence

    FORMAT, N_FUNCTIONS = _FORMAT, 2  # the file format and the nlpsol Functions a file holds (_functions)

    def _meta(self) -> dict:
        return {"format": self.FORMAT, "problem": self.problem.key(), "method": self.method, "options": self.options}

    def _functions(self) -> list:
        return [self._cold, self._warm]

    def save(self, path: str | pathlib.Path):
        """Write the solver (metadata, its nlpsol Functions) to path atomically."""
        path = pathlib.Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
        os.close(fd)
        try:
            s = ca.FileSerializer(tmp)
            s.pack(json.dumps(self._meta(), sort_keys=True, default=str))
            for F in self._functions():
                s.pack(F)
            del s  # flushes and closes the file
            os.replace(tmp, path)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)

    @classmethod
    def load(cls, path: str | pathlib.Path, problem: OcpProblem) -> "OcpSolver":
        """Read a solver written by :meth:`save` for ``problem`` (raises on a bad or foreign file)."""
        d = ca.FileDeserializer(str(path))
        meta = json.loads(d.unpack())
        if not isinstance(meta, dict) or meta.get("format") != cls.FORMAT:
            raise ValueError(f"{path}: not an {cls.FORMAT} file")
        if meta.get("problem") != json.loads(json.dumps(problem.key())):
            raise ValueError(f"{path}: built for another problem")
        fns = [d.unpack() for _ in range(cls.N_FUNCTIONS)]
        if not all(isinstance(F, ca.Function) for F in fns):
            raise ValueError(f"{path}: truncated solver file")
        self = cls.__new__(cls)
        self._restore(problem, meta, fns)
        self.build_time_s = 0.0
        self.loaded = True
        return self

    def _restore(self, problem: OcpProblem, meta: dict, fns: list):
        self._setup(problem, meta["method"], None)
        self.options = dict(meta["options"])
        self._cold, self._warm = fns
