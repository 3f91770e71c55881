"""The subproblems solved by fatrop in the stage layout, with IPOPT where fatrop fails.

:class:`FatropSolver` is an :class:`~.solver.OcpSolver` (IPOPT, the same problem in the
IPOPT layout: bounds, parameters, x0, the trajectory, the constraint check) that solves with
fatrop, casadi's structure-exploiting interior-point solver (a Riccati recursion over the
stages), on the same problem written stage by stage (:mod:`.stages`, fatrop's manual structure).
A solve maps the IPOPT layout's x0 and bounds to the stages, solves, maps the solution back and
evaluates it with the IPOPT NLP (the objective and ``max_violation`` of :class:`OcpSolution` are
that NLP's). Where fatrop does not report success, the same subproblem is solved by IPOPT from the
same start (``OcpSolution.ipopt_fallback``; ``fallback=False``: not, the failure is returned).

casadi passes fatrop only the primal start (no multipliers): a warm solve starts from the given
trajectory with a smaller initial barrier parameter (:data:`FATROP_WARM`). casadi 3.8's fatrop interface
creates a new fatrop solver whenever the number of equality or inequality rows of a stage changes
(a linearised pair comes or goes, a bound becomes fixed) and then gives it none of the options (fatrop's
defaults: tolerance 1e-8, constraint violation 1e-4, mu_init 0.1); so every such structure gets its own
nlpsol here (:meth:`_solver_for`), whose first solve sets the options. Its per-stage kernels
are compiled as the IPOPT transcription's are (:mod:`.kernels`), and the whole solver is saved
(:meth:`save`, :meth:`load`; :mod:`.cache`).
"""

from __future__ import annotations

import dataclasses
import pathlib
import time

import casadi as ca
import numpy as np

from ..dynamics.objective import Objective
from ..dynamics.trajectory import MidpointTrajectory
from .kernels import compiled
from .problem import OcpProblem
from .solution import INCONSISTENT_BOUNDS, OcpSolution, WarmStart
from .solver import OcpSolver
from .stages import link_function, stage_layout, stage_nlp

#: fatrop's options of every solve (overridden by ``options``). fatrop's own defaults stop at a constraint
#: violation of 1e-4; the rows are kept to IPOPT's 1e-9 here. Its tolerance (of the scaled KKT error) is
#: 1e-6, not IPOPT's 1e-8: below about 1e-7 fatrop stalls on step (iii)'s subproblems (every iteration needs a
#: primal regularisation of ~1e-3 in its Riccati recursion where IPOPT's factorisation needs none, and the
#: dual infeasibility stays at 1e-7 for hundreds of iterations; docs/steps.md)
FATROP_OPTIONS = {"tolerance": 1e-6, "constr_viol_tol": 1e-9, "max_iter": 500, "print_level": 0}

#: fatrop's options added for warm-started solves (the start is the last solution)
FATROP_WARM = {"mu_init": 1e-5}

#: structures whose nlpsol is kept (:meth:`FatropSolver._solver_for`)
_POOL = 16


class FatropSolver(OcpSolver):
    """fatrop on the stage layout of an :class:`OcpProblem`, IPOPT as the fallback (module docstring).

    options: fatrop's (over :data:`FATROP_OPTIONS`); warm_options: over :data:`FATROP_WARM` for warm
    solves; ipopt_options: the fallback's (over :data:`~.solver.IPOPT_OPTIONS`); kernel_cache: where
    the compiled kernels of both are kept; fallback: solve with IPOPT where fatrop fails.
    """

    #: how far (relative) two solves of one subproblem may differ in J: at fatrop's tolerance of 1e-6 the
    #: barrier leaves J up to ~1e-5 above the optimum (7.6e-6 on stud_welding seg00's first subproblem),
    #: and by a few 1e-9 differently from solve to solve; the trust region's "did not increase" allows it
    #: (at IPOPT's 1e-9, a repeated subproblem was rejected five times on seg11)
    objective_accuracy = 1e-5

    def __init__(self, problem: OcpProblem, f_id: ca.Function, options: dict | None = None,
                 kernel_cache: str | pathlib.Path | None = None, ipopt_options: dict | None = None,
                 warm_options: dict | None = None, fallback: bool = True):
        t0 = time.perf_counter()
        stage_layout(problem)  # raises for problems without a stage layout
        super().__init__(problem, f_id, "ipopt", ipopt_options, kernel_cache)
        self.fatrop_options = {**FATROP_OPTIONS, **(options or {})}
        self.warm_options = {**FATROP_WARM, **(warm_options or {})}
        self.fallback = fallback
        snlp = stage_nlp(problem, f_id, (lambda F: compiled(F, kernel_cache)) if kernel_cache else None)
        self._fcold = self._nlpsol(snlp.nlp, snlp.derivatives(), snlp.layout, "ocp_fatrop", {})
        self._fwarm = self._nlpsol(snlp.nlp, snlp.derivatives(), snlp.layout, "ocp_fatrop_warm", self.warm_options)
        self._init_maps()
        self.build_time_s = time.perf_counter() - t0

    def _nlpsol(self, nlp: ca.Function, derivatives: dict, lay, name: str, extra: dict) -> ca.Function:
        opts = {"structure_detection": "manual", **lay.structure, "print_time": False,
                "error_on_fail": False, "cache": derivatives, "fatrop": {**self.fatrop_options, **extra}}
        return ca.nlpsol(name, "fatrop", nlp, opts)

    def _solver_for(self, warm: bool, wl, wu, gl, gu) -> ca.Function:
        """The nlpsol of a solve: one per structure (rows and bounds per stage that are equalities and
        inequalities, see the module docstring) and start (cold or warm), made from the saved ones."""
        eq_x, eq_g = wl == wu, gl == gu
        free_x, free_g = np.isinf(wl) & np.isinf(wu), np.isinf(gl) & np.isinf(gu)
        key = (warm, np.packbits(np.concatenate([eq_x, free_x, eq_g, free_g])).tobytes())
        if key not in self._pool:
            if len(self._pool) >= _POOL:
                self._pool.pop(next(iter(self._pool)))
            base = self._fwarm if warm else self._fcold
            derivatives = {k: base.get_function(k) for k in ("nlp_grad_f", "nlp_jac_g", "nlp_hess_l")}
            self._pool[key] = self._nlpsol(base.oracle(), derivatives, self.layout, base.name(),
                                           self.warm_options if warm else {})
        return self._pool[key]

    def _init_maps(self):
        pb = self.problem
        self.layout = lay = stage_layout(pb)
        self.method = "fatrop"
        self._copy = np.flatnonzero(lay.ip_x >= 0)
        self._rows = np.flatnonzero(lay.ip_row >= 0)
        sl = lay.slots
        self._hn = np.flatnonzero(sl["hn"])
        hn_rows = np.flatnonzero(sl["hn_row"])
        # hn free at a knot: the next phase's h (not after the last interval: h_M = h_{M-1} there)
        self._knots = hn_rows[[k for k in range(pb.M - 1) if k % pb.N == pb.N - 1]]
        self._rate0 = np.flatnonzero(sl["rate0"])
        if pb.ramp_time is not None:
            self._s = np.flatnonzero(sl["s"]).reshape(pb.M + 1, pb.n)
            self._hp = np.flatnonzero(sl["hp"])
            self._link = link_function(pb).map(pb.M)
        self.fallbacks = 0  # subproblems IPOPT solved after fatrop failed, over this object's life
        self._pool = {}  # (warm, structure) -> nlpsol (_solver_for)

    # ------------------------------------------------------------------ layout

    def to_stages(self, x: np.ndarray, holds) -> np.ndarray:
        """The stage vector of an IPOPT-layout point x (the rate states from its torques)."""
        pb = self.problem
        w = np.zeros(self.layout.nw)
        w[self._copy] = x[self.layout.ip_x[self._copy]]
        if pb.ramp_time is not None:
            tr = self.trajectory(x)
            w[self._s[1:].ravel()] = np.array(self._link(tr.qdd.T, (tr.u / pb.u_max).T, tr.qd[:-1].T,
                                                         tr.qd[1:].T)).T.ravel()
            w[self._s[0]] = np.asarray(holds[0], float) * pb.ramp_time / pb.u_max
            w[self._hp[1:]] = tr.interval_h
            w[self._hp[0]] = 0.0
        return w

    def from_stages(self, w: np.ndarray) -> np.ndarray:
        """The IPOPT-layout point of a stage vector (the times t_s, t_f from the phases' h)."""
        x = np.zeros(self.nx)
        keep = self._copy[~np.isin(self._copy, self._hn)]  # h from the states, not from hn
        x[self.layout.ip_x[keep]] = w[keep]
        o, P = self._off, self.P
        t = np.concatenate([[0.0], np.cumsum(self.N * x[o["h"]:o["h"] + P])])
        x[o["ts"]:o["ts"] + P], x[o["tf"]:o["tf"] + P] = t[:-1], t[1:]
        return x

    def stage_bounds(self, lbx, ubx, lbg, ubg, holds) -> tuple[np.ndarray, ...]:
        """lbx, ubx, lbg, ubg of the stages from those of the IPOPT layout (and the rate holds)."""
        pb, lay = self.problem, self.layout
        wl, wu = np.full(lay.nw, -np.inf), np.full(lay.nw, np.inf)
        wl[self._copy], wu[self._copy] = lbx[lay.ip_x[self._copy]], ubx[lay.ip_x[self._copy]]
        wl[self._hn], wu[self._hn] = -np.inf, np.inf
        if pb.ramp_time is not None:
            wl[self._s[0]] = wu[self._s[0]] = np.asarray(holds[0], float) * pb.ramp_time / pb.u_max
            wl[self._hp[0]] = wu[self._hp[0]] = 0.0
        gl, gu = np.zeros(lay.ng), np.zeros(lay.ng)
        gl[self._rows], gu[self._rows] = lbg[lay.ip_row[self._rows]], ubg[lay.ip_row[self._rows]]
        gl[self._knots], gu[self._knots] = -np.inf, np.inf
        gl[self._rate0], gu[self._rate0] = -np.inf, 0.0
        return wl, wu, gl, gu

    # ------------------------------------------------------------------ solve

    def solve(self, init: MidpointTrajectory, q_lb, q_ub, objective: Objective = Objective(),
              warm: WarmStart | None = None, *, torque_lb=None, torque_ub=None, collision_rows=None,
              collision_lb=None, end_lb=None, end_ub=None, l1_weights=None, l1_center=None,
              l1_radius=None, qdd_weights=None, travel_weights=None, rate_holds=None, qd_lb=None,
              qd_ub=None) -> OcpSolution:
        """As :meth:`OcpSolver.solve`, by fatrop (IPOPT where it fails); ``warm`` selects the warm
        options and its primal point is the start (fatrop takes no multipliers)."""
        kw = dict(torque_lb=torque_lb, torque_ub=torque_ub, collision_rows=collision_rows,
                  collision_lb=collision_lb, end_lb=end_lb, end_ub=end_ub, l1_weights=l1_weights,
                  l1_center=l1_center, l1_radius=l1_radius, qdd_weights=qdd_weights,
                  travel_weights=travel_weights, rate_holds=rate_holds, qd_lb=qd_lb, qd_ub=qd_ub)
        p = self.parameters(objective, collision_rows, l1_weights, qdd_weights, travel_weights)
        lbx, ubx = self.bounds(q_lb, q_ub, torque_lb, torque_ub, qd_lb, qd_ub)
        lbg, ubg = self.constraint_bounds(collision_lb, end_lb, end_ub, l1_center, l1_radius, rate_holds)
        if np.any(lbx > ubx):
            return OcpSolution(init, float("nan"), False, INCONSISTENT_BOUNDS, 0, 0.0, None,
                               float(np.max(lbx - ubx)))
        n = self.n
        holds = rate_holds if rate_holds is not None else (np.zeros(n), np.zeros(n))
        x0 = self.initial_point(init)
        if warm is not None and warm.x.size == self.nx:
            x0 = warm.x
        wl, wu, gl, gu = self.stage_bounds(lbx, ubx, lbg, ubg, holds)
        solver = self._solver_for(warm is not None, wl, wu, gl, gu)
        t0 = time.perf_counter()
        try:
            res = solver(x0=np.clip(self.to_stages(np.clip(x0, lbx, ubx), holds), wl, wu), p=p, lbx=wl, ubx=wu,
                         lbg=gl, ubg=gu)
            stats = solver.stats()
            ok, flag = bool(stats["success"]), str(stats.get("return_status", "unknown"))
            its = int(stats.get("iter_count", 0))
        except RuntimeError as exc:  # fatrop raised (casadi: "An exception was raised in the solver")
            res, ok, flag, its = None, False, f"Exception: {exc}".splitlines()[0], 0
        dt = time.perf_counter() - t0
        if not ok and self.fallback:
            self.fallbacks += 1
            sol = OcpSolver.solve(self, init, q_lb, q_ub, objective, None, **kw)
            return dataclasses.replace(sol, status=f"{sol.status} (IPOPT after fatrop: {flag})",
                                       iterations=sol.iterations + its, solve_time_s=sol.solve_time_s + dt,
                                       ipopt_fallback=True)
        if res is None:
            return OcpSolution(init, float("nan"), False, f"fatrop: {flag}", its, dt, None, float("nan"))
        x = self.from_stages(np.array(res["x"]).ravel())
        xc = self._projected(x, lbx, ubx)
        f, g = self.evaluate_constraints(xc, p)
        viol = float(np.max(np.maximum(lbg - g, g - ubg), initial=0.0))
        lam = np.zeros(self.ng)
        lam[self.layout.ip_row[self._rows]] = np.array(res["lam_g"]).ravel()[self._rows]
        return OcpSolution(self.trajectory(xc), f, ok, f"fatrop: {flag}", its, dt,
                           WarmStart(x, np.zeros(self.nx), lam), viol, lam)

    # ------------------------------------------------------------------ persistence

    FORMAT, N_FUNCTIONS = "ecomotion-ocp-fatrop-2", 4

    def _meta(self) -> dict:
        return {"format": self.FORMAT, "problem": self.problem.key(), "method": "fatrop",
                "options": self.fatrop_options, "warm_options": self.warm_options,
                "ipopt_options": self.options, "fallback": self.fallback}

    def _functions(self) -> list:
        return [self._cold, self._warm, self._fcold, self._fwarm]

    def _restore(self, problem: OcpProblem, meta: dict, fns: list):
        self._setup(problem, "ipopt", None)
        self.options = dict(meta["ipopt_options"])
        self.fatrop_options, self.warm_options = dict(meta["options"]), dict(meta["warm_options"])
        self.fallback = bool(meta["fallback"])
        self._cold, self._warm, self._fcold, self._fwarm = fns
        self._init_maps()
