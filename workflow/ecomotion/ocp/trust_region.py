"""Step (iii)'s iteration: optimal control steps kept collision free by trust regions (paper II-F).

Starting from a certified trajectory (the velocity-tuned one), every
iteration k solves the discrete problem (:mod:`.transcription`) around the
last accepted iterate q^k with, per node i,

* the linearised clearance of the nearest body pairs (:mod:`ecomotion.geometry.linearize`):
  d(q_i^k) + a^T (q_i - q_i^k) >= d_c + ``margin_m`` for every pair within
  d_c + ``activation_m``, nearest first, at most ``collision_slots`` pairs per
  node (``trust_region="geometric"``, default);
* a step box |q_ij - q_ij^k| <= r_i / w_j(q_i^k), which lets joint j move any
  robot point by at most r_i [m] (w_j the lever arm of joint j,
  :meth:`CollisionModel.weights`).

The new trajectory is accepted only if its whole continuous motion is
certified at clearance >= d_c (:func:`certify_trajectory`) and it does not
increase the objective. The step box is a trust region in the usual sense:
after an accepted step at which some node's box was active, every r_i grows by
``radius_growth`` (without a cap); a rejected step shrinks it by
``radius_shrink`` at the nodes around the intervals whose certificate failed
(everywhere if the subproblem failed), the margin of the linearised pairs grows
by ``margin_m`` there (up to ``margin_max_m``: the rows held at the nodes but the
motion between them came closer), and the step is solved again from q^k.

``trust_region="paper"`` replaces the linearised pairs and the step box by the
paper's sensitivity constraint in its 1-norm form, sum_j w1_j(q_i^k) |q_ij - q_ij^k|
<= beta_i (phi(q_i^k) - d_c - margin) with the paper's 1-norm weights
w1_j = max_p ||dp/dq_j||_1 (beta_i = 1 at first, halved where the certificate
fails, doubled after an accepted step up to 1): the paper's method.

Converged (status "converged"): an accepted step at which no step-box bound
is active and whose relative objective change is below ``rel_tol``, or whose
largest joint step [rad] and largest relative time-step change are both below ``step_tol`` with no box active;
or, at a clearance bound, a rejected step that would gain less than ``rel_tol`` in the solved objective
and fails the certificate where nothing is left to shrink (the radius at its floor and the margin at its
ceiling near the failure, no new pair), so that every further subproblem would be the same. Other ends:
"max_iterations" (``max_iterations`` accepted steps), "stalled" (
``max_rejections`` rejections in a row), "fallback" (no step accepted). Only
accepted steps count as iterations; rejected ones are counted apart.

Regularisation of the flat directions. The wrist torques hardly enter u^T u,
so wrist motions are almost free: the optimum of J alone swings the wrist (to
lower the main axes' inertia), and the midpoint rule leaves one more free mode,
node velocities that alternate in sign from node to node while the positions
stand still (their midpoint average is zero). The solved objective therefore adds

    sum_i [ h_i ( eps_u ||u_i/u_max||^2 + eps_v ||qd_i/qd_max||^2 + eps_a ||tau_a qdd_i/qd_max||^2 )
            + eps_t sum_j |q_{i+1,j} - q_ij| / qd_max,j ]

(``regularization``, ``velocity_regularization``, ``acceleration_regularization``,
``travel_regularization``; qd at the interval midpoints, tau_a = 0.1 s): the
acceleration term removes the alternating mode, the velocity, acceleration and
travel terms keep free joints on short, monotone motions. The travel term (the
time each joint's travel takes at its speed limit) is a constant for a joint that
moves monotonically, so it moves the optimum only where a joint turns back. J as
the user defined it is what is reported and compared.

The wrist's turns (``wrist_turns``, on by default; issue 25). Regularising is not enough to keep
J's optimum from swinging the wrist (docs/steps.md): so the wrist is also constrained. Every wrist
joint moves in the direction the start (the velocity-tuned motion) moves it between two of its
turning points (counted with the 0.25 deg dead band), as bounds on the node velocities (0 <= qd or
qd <= 0), and a wrist joint the start holds still (its motion spans less than the band) stays
within the band. So the optimised wrist turns back at most where the tuned one does, and travels the
sum of the spans between its turns: J is then the optimum under the wrist criteria of issue 25.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np

from ..dynamics.objective import Objective, evaluate
from ..dynamics.torque_rate import gravity_rows
from ..dynamics.trajectory import MidpointTrajectory
from ..dynamics.wrist import REVERSAL_EXCURSION_RAD, node_directions, positions_with_turns, run_corridors, wrist_joints
from ..geometry.certificate import certify_trajectory
from ..geometry.collision import CollisionModel
from ..geometry.linearize import PairFinder
from .problem import OcpProblem
from .solver import OcpSolver

#: multiplier above which a trust-region row counts as active
_ACTIVE_MULTIPLIER = 1e-7

#: relative tolerance of "the objective did not increase" for acceptance (a solver may say its own:
#: ``objective_accuracy``, fatrop's is larger, ocp/fatrop.py)
_NO_INCREASE = 1e-9


@dataclass(frozen=True)
class OcpSettings:
    """Settings of the trust-region iteration (see the module docstring)."""

    method: str = "ipopt"  # subproblem solver: "ipopt", "fatrop" (IPOPT where it fails, ocp/fatrop.py) or "sqp"
    trust_region: str = "geometric"  # "geometric" (linearised pairs + step box) or "paper"
    max_iterations: int = 60  # accepted steps
    max_rejections: int = 12  # rejected steps in a row before "stalled"
    rel_tol: float = 1e-4  # converged: relative objective change below this, no box active
    step_tol: float = 1e-5  # converged: largest joint step [rad] and relative time-step change below this, no box active
    margin_m: float = 3e-3  # linearised pairs are kept at d_c + margin [m]
    margin_max_m: float = 0.02  # largest margin after certificate failures [m]
    activation_m: float = 0.05  # pairs within d_c + activation (+ box reach) are linearised [m]
    collision_slots: int = 6  # linearised pairs per node
    radius_start_m: float = 0.3  # first step box: any joint moves any robot point by at most this [m]
    radius_growth: float = 2.0
    radius_shrink: float = 0.5
    radius_min_m: float = 1e-4
    backtrack_window: int = 3  # nodes on each side of a failing interval whose boxes shrink
    regularization: float = 1e-3  # weight of sum h ||u/u_max||^2 in the solved objective
    velocity_regularization: float = 3e-2  # weight of sum h ||qd/qd_max||^2 in the solved objective (docs/steps.md: why 3e-2)
    acceleration_regularization: float = 1e-2  # weight of sum h ||tau_a qdd/qd_max||^2 (tau_a = 0.1 s)
    travel_regularization: float = 0.0  # weight of sum_j |travel_j| / qd_max_j [s] in the solved objective
    end_torques: bool = True  # torque limits also at both ends of every interval (else midpoints only, as the paper)
    wrist_turns: bool = True  # the wrist joints keep the start's turns: no new reversal, a still joint stays still (issue 25)
    ipopt_tol: float = 1e-8


@dataclass(frozen=True)
class IterationLog:
    iteration: int  # accepted steps before this attempt
    accepted: bool
    objective: float  # the user's J of the attempt (nan if the subproblem failed)
    objective_change: float  # relative to the last accepted iterate (negative: better)
    solved_change: float  # the same for the objective the subproblems minimise (J plus regularisation):
    #                      what the stopping rule compares with rel_tol (positive: better)
    radius_min_m: float  # smallest step-box radius over the nodes (paper: smallest beta)
    radius_max_m: float
    box_active: int  # nodes at which a step-box bound is active
    pairs_active: int  # linearised pair rows active at the solution
    step_rad: float  # largest |q - q^k| over nodes and joints
    min_clearance_m: float  # smallest clearance seen by the certificate (nan if not certified)
    certified: bool
    solver_status: str
    solver_iterations: int
    wall_time_s: float


@dataclass(frozen=True)
class OptimizationResult:
    trajectory: MidpointTrajectory
    objective: float  # the user's J of the result
    start_objective: float
    status: str  # "converged", "max_iterations", "stalled", "fallback"
    reason: str
    iterations: int  # accepted steps
    rejected: int  # rejected steps in all
    solver_iterations: int  # subproblem solver iterations in all
    regularization_share: float  # regularisation term / J at the result
    log: tuple[IterationLog, ...] = field(default_factory=tuple)
    solve_time_s: float = 0.0
    min_clearance_m: float = float("nan")
    ipopt_fallbacks: int = 0  # subproblems IPOPT solved after fatrop failed (method "fatrop")


def problem_for(robot, n_phases: int, N: int, settings: OcpSettings, objective: Objective | None = None) -> OcpProblem:
    """The discrete problem that ``settings`` needs for a robot's motion of n_phases phases of N intervals
    (with the robot's friction, and the electrical block if ``objective`` has an electrical term)."""
    geometric = settings.trust_region == "geometric"
    electrical = objective is not None and objective.electrical
    motors = objective.motors if electrical else None
    return OcpProblem(robot.nq, n_phases, N, robot.q_lower, robot.q_upper, robot.qd_max, robot.u_max,
                      end_torques=settings.end_torques,
                      collision_slots=settings.collision_slots if geometric else 0,
                      l1_trust_region=not geometric, state_cost=settings.velocity_regularization > 0,
                      acceleration_cost=settings.acceleration_regularization > 0,
                      travel_cost=settings.travel_regularization > 0,
                      friction=getattr(robot, "friction", None),
                      electrical=electrical, copper=motors.copper_coefficient() if electrical else None,
                      recovery=motors.recovered_fraction() if electrical else 0.0,
                      ramp_time=(robot.u_max / robot.torque_rate.limits) if getattr(robot, "torque_rate", None)
                      else None, armature=np.asarray(robot.model.armature, float).copy())


def solver_options(settings: OcpSettings) -> dict:
    """The subproblem solver's options that ``settings`` sets (fatrop's: its IPOPT fallback's)."""
    if settings.method == "fatrop":
        return {"ipopt_options": {"tol": settings.ipopt_tol}}
    return {"tol": settings.ipopt_tol} if settings.method == "ipopt" else {}


def solve_objective(objective: Objective, u_max: np.ndarray, regularization: float,
                    qd_max: np.ndarray | None = None, velocity_regularization: float = 0.0) -> Objective:
    """The objective the subproblems minimise: the user's plus the normalised torque (and velocity)
    regularisation."""
    n = len(u_max)
    R = objective.R_matrix(n) + regularization * np.diag(1.0 / np.asarray(u_max, float) ** 2)
    Q = None if objective.Q is None else np.asarray(objective.Q, float)
    if velocity_regularization > 0:
        Qv = np.zeros((2 * n, 2 * n))
        Qv[n:, n:] = velocity_regularization * np.diag(1.0 / np.asarray(qd_max, float) ** 2)
        Q = Qv if Q is None else Q + Qv
    return dataclasses.replace(objective, Q=Q, R=R)


def regularized(objective: Objective, pb: OcpProblem, settings: OcpSettings) -> tuple[Objective, dict]:
    """The objective the subproblems minimise (see the module docstring) and the extra arguments of
    :meth:`OcpSolver.solve` it needs (the acceleration weights)."""
    obj = solve_objective(objective, pb.u_max, settings.regularization, pb.qd_max, settings.velocity_regularization)
    kw = {"qdd_weights": settings.acceleration_regularization * (0.1 / pb.qd_max) ** 2} if pb.acceleration_cost else {}
    if pb.travel_cost:
        kw["travel_weights"] = settings.travel_regularization / pb.qd_max
    return obj, kw


#: the box of a wrist joint that the start does not move at all [rad, rad/s]
_STILL_RAD = 1e-6
#: each of a wrist joint's runs between two turns may span this fraction of its tuned span further at
#: either end (4 %: the travel at most 8 % further, under the criterion's 10 % with room for the turns
#: inside an interval)
_RUN_SLACK = 0.04


def wrist_bounds(start: MidpointTrajectory, pb: OcpProblem) -> tuple[np.ndarray, ...] | None:
    """The wrist bounds of ``settings.wrist_turns``: node velocity bounds (M+1, n) that keep the
    direction the start moves each wrist joint in between its turning points
    (:func:`ecomotion.dynamics.wrist.node_directions`), and node position bounds (M+1, n) that keep
    each run within its tuned range widened by ``_RUN_SLACK`` of its span at either end
    (:func:`ecomotion.dynamics.wrist.run_corridors`) and a wrist joint the start holds still (within the
    dead band) within the band, so that the optimised wrist turns back at most where the start does and
    travels at most 8 % further (None for a robot without a wrist)."""
    joints = wrist_joints(pb.n)
    if not joints:
        return None
    signs, still = node_directions(start, joints)
    vmax = np.broadcast_to(pb.qd_max, signs.shape)
    qd_lb, qd_ub = np.where(signs > 0, 0.0, -vmax), np.where(signs < 0, 0.0, vmax)
    q_lb, q_ub = run_corridors(start, joints, _RUN_SLACK)
    for j in np.flatnonzero(still):
        x = positions_with_turns(start, j)
        lo, hi = float(x.min()), float(x.max())
        if np.all(signs[1:-1, j] != 0):  # monotone: between its ends, which lie within the band
            q_lb[:, j], q_ub[:, j] = lo, hi
        elif hi - lo == 0.0:  # it does not move at all: nor does the optimised wrist (no out-and-back within
            # the band); a box of 1 urad and 1 urad/s rather than fixed variables, which IPOPT would remove
            q_lb[:, j], q_ub[:, j] = lo - _STILL_RAD, lo + _STILL_RAD
            qd_lb[:, j], qd_ub[:, j] = -_STILL_RAD, _STILL_RAD
        else:  # hiccups: the nodes within the band (the motion between them can leave it by its curvature)
            pad = 0.45 * max(REVERSAL_EXCURSION_RAD - (hi - lo), 0.0)
            q_lb[:, j], q_ub[:, j] = lo - pad, hi + pad
    return qd_lb, qd_ub, q_lb, q_ub


def paper_weights(cm: CollisionModel, q: np.ndarray) -> np.ndarray:
    """The paper's 1-norm weights w1_j(q) = max_p ||dp/dq_j||_1 over the robot's support points."""
    return cm.weights(q, norm=1)


class _Linearisation:
    """Step box and linearised pair rows around one accepted iterate."""

    def __init__(self, finder: PairFinder, traj: MidpointTrajectory, settings: OcpSettings, margin: np.ndarray,
                 forced: list[set]):
        cm = finder.cm
        q = traj.q
        self.finder, self.q, self.d_c, self.K = finder, q, cm.d_c, settings.collision_slots
        self.w = np.array([np.maximum(cm.weights(qi), 1e-6) for qi in q])
        self.reach = cm.d_c + float(np.max(margin)) + settings.activation_m
        self.pairs = [finder.nearest(q[i], self.reach, self.K, forced[i]) if 0 < i < len(q) - 1 else None
                      for i in range(len(q))]
        self.set_margin(margin)

    def force(self, nodes, forced: list[set], margin: np.ndarray):
        """Linearise again at ``nodes`` with their forced pairs, then the rows with ``margin``."""
        for i in nodes:
            if 0 < i < len(self.q) - 1:
                self.pairs[i] = self.finder.nearest(self.q[i], self.reach, self.K, forced[i])
        self.set_margin(margin)

    def set_margin(self, margin: np.ndarray):
        """Rows A_i q_i >= b_i keeping every linearised pair of node i at d_c + margin_i."""
        n = self.q.shape[1]
        self.A = np.zeros((len(self.q), self.K, n))
        self.b = np.full((len(self.q), self.K), -np.inf)
        for i, pr in enumerate(self.pairs):
            if pr is not None and len(pr.d):
                a, b = pr.rows(self.d_c + margin[i])
                k = len(b)
                self.A[i, :k], self.b[i, :k] = a, np.minimum(b, a @ self.q[i])  # never cut off q^k itself

    def box(self, radius: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        half = radius[:, None] / self.w
        lb, ub = self.q - half, self.q + half
        lb[0] = ub[0] = self.q[0]
        lb[-1] = ub[-1] = self.q[-1]
        return lb, ub


def _near(failed, size: int, window: int) -> np.ndarray:
    mask = np.zeros(size, bool)
    for k in failed:
        mask[max(0, k - window): k + window + 2] = True
    return mask


def optimize(solver: OcpSolver, cm: CollisionModel, start: MidpointTrajectory, objective: Objective,
             settings: OcpSettings = OcpSettings(), turns_of: MidpointTrajectory | None = None) -> OptimizationResult:
    """Improve a certified trajectory by trust-region steps of the optimal control problem (with
    ``wrist_turns``, the wrist keeps the turns of ``turns_of``, default ``start``)."""
    t0 = time.perf_counter()
    pb = solver.problem
    u_max = pb.u_max
    obj_solve, reg_kw = regularized(objective, pb, settings)
    qdd_w, travel_w = reg_kw.get("qdd_weights"), reg_kw.get("travel_weights")

    def solved(traj: MidpointTrajectory) -> float:
        """The objective the subproblems minimise, at traj (the user's J plus the regularisation)."""
        v = evaluate(traj, obj_solve).objective
        if qdd_w is not None:
            v += float(np.sum(traj.interval_h[:, None] * qdd_w * traj.qdd ** 2))
        if travel_w is not None:
            v += float(np.sum(travel_w * np.abs(np.diff(traj.q, axis=0))))
        return v

    paper = settings.trust_region == "paper"
    if settings.trust_region not in ("geometric", "paper"):
        raise ValueError(f"trust_region: 'geometric' or 'paper', got {settings.trust_region!r}")
    finder = None if paper else PairFinder(cm)
    current = start
    J0 = evaluate(start, objective).objective
    J, Jreg = J0, solved(start)
    m = len(start.q)
    radius = np.full(m, 1.0 if paper else settings.radius_start_m)  # paper: beta per node
    margin = np.full(m, settings.margin_m)  # per node; grows where the certificate failed
    forced = [set() for _ in range(m)]  # pairs that failed a certificate near each node: always linearised
    warm = None
    logs: list[IterationLog] = []
    accepted = rejected_in_row = rejected = solver_its = fallbacks = 0
    status, reason = "max_iterations", f"stopped after {settings.max_iterations} accepted steps"
    min_clear = certify_trajectory(cm, start).min_clearance_m
    if pb.ramp_time is not None:  # the torque profile starts and ends at the holding torques (fixed ends)
        reg_kw = {**reg_kw, "rate_holds": tuple(gravity_rows(cm.robot.model, start.q[[0, -1]]))}
    turns = wrist_bounds(start if turns_of is None else turns_of, pb) if settings.wrist_turns else None
    if turns is not None:
        reg_kw = {**reg_kw, "qd_lb": turns[0], "qd_ub": turns[1]}
    lin = None
    while accepted < settings.max_iterations:
        ti = time.perf_counter()
        if paper:
            kw, lb, ub = _paper_step(cm, current, radius, settings)
        else:
            if lin is None:
                lin = _Linearisation(finder, current, settings, margin, forced)
            lb, ub = lin.box(radius)
            kw = dict(collision_rows=lin.A, collision_lb=lin.b)
        step_lb, step_ub = lb, ub
        if turns is not None:  # a still wrist joint's band, inside the step box
            lb, ub = np.maximum(lb, turns[2]), np.minimum(ub, turns[3])
        sol = solver.solve(current, lb, ub, obj_solve, warm, **kw, **reg_kw)
        solver_its += sol.iterations
        fallbacks += sol.ipopt_fallback
        tr = sol.trajectory
        step = float(np.max(np.abs(tr.q - current.q))) if sol.converged else float("nan")
        # the time steps are variables too: a step that leaves q alone may still move h
        step_h = float(np.max(np.abs(tr.h - current.h) / current.h)) if sol.converged else float("nan")
        box_nodes, pairs_active = 0, 0
        Jn, Jn_reg, cert = float("nan"), float("nan"), None
        if sol.converged:
            Jn, Jn_reg = evaluate(tr, objective).objective, solved(tr)
            if paper:  # the 1-norm ball binds where its row's multiplier is nonzero (pinned nodes too)
                lam = sol.multipliers[solver.l1_radius_rows()]
                box_nodes = int(np.sum(np.abs(lam[1:-1]) > _ACTIVE_MULTIPLIER))
            else:
                at_box = ((np.abs(tr.q - lb) < 1e-7) & (lb <= step_lb)) | ((np.abs(tr.q - ub) < 1e-7) & (ub >= step_ub))
                at_box[[0, -1]] = False
                box_nodes = int(np.sum(np.any(at_box & ((ub - lb) > 1e-9), axis=1)))
            if not paper and pb.collision_slots:
                act = np.einsum("ikn,in->ik", lin.A, tr.q) - lin.b
                pairs_active = int(np.sum(np.isfinite(lin.b) & (act < 1e-6)))
            if Jn_reg <= Jreg + getattr(solver, "objective_accuracy", _NO_INCREASE) * max(1.0, abs(Jreg)):
                cert = certify_trajectory(cm, tr)
        ok = cert is not None and cert.ok
        logs.append(IterationLog(accepted, ok, Jn, (Jn - J) / max(abs(J), 1e-12),
                                 (Jreg - Jn_reg) / max(abs(Jreg), 1e-12), float(radius.min()),
                                 float(radius.max()), box_nodes,
                                 pairs_active, step, cert.min_clearance_m if cert is not None else float("nan"),
                                 ok, sol.status, sol.iterations, time.perf_counter() - ti))
        if ok:
            change = (Jreg - Jn_reg) / max(abs(Jreg), 1e-12)
            current, J, Jreg, warm, min_clear = tr, Jn, Jn_reg, sol.warm, cert.min_clearance_m
            accepted += 1
            rejected_in_row = 0
            lin = None
            if box_nodes == 0 and (change < settings.rel_tol or max(step, step_h) < settings.step_tol):
                status = "converged"
                reason = f"objective change {change:.1e} below {settings.rel_tol:g} with no step bound active" \
                    if change < settings.rel_tol else f"step {step:.1e} rad (time steps {step_h:.1e} relative) below {settings.step_tol:g}"
                break
            if paper:
                radius = np.minimum(1.0, radius * settings.radius_growth)
            elif box_nodes:  # the box limited the step: a larger one everywhere
                radius = radius * settings.radius_growth
        else:
            rejected += 1
            rejected_in_row += 1
            before = (radius.copy(), margin.copy())
            if cert is not None and cert.failed_intervals:
                # the linearised rows held at the nodes but the motion between them came closer:
                # keep the pairs further away there, and take a smaller step
                near = _near(cert.failed_intervals, m, settings.backtrack_window)
                radius = np.where(near, radius * settings.radius_shrink, radius)
                margin = np.where(near, np.minimum(margin + settings.margin_m, settings.margin_max_m), margin)
                touched = set()
                for k, pair in zip(cert.failed_intervals, cert.failed_pairs):
                    for i in np.flatnonzero(_near([k], m, settings.backtrack_window)):
                        if pair not in forced[i]:
                            forced[i].add(pair)
                            touched.add(int(i))
                if lin is not None:
                    lin.force(sorted(touched), forced, margin)
            else:
                touched = set()
                radius = radius * settings.radius_shrink
            radius = np.maximum(radius, 0.0 if paper else settings.radius_min_m)
            # nothing left to change: the radius at its floor and the margin at its ceiling where the
            # certificate failed, and no new pair to linearise; the next subproblem would be this one
            same = (not touched and np.array_equal(radius, before[0]) and np.array_equal(margin, before[1]))
            if rejected_in_row >= settings.max_rejections or same:
                why = sol.status if not sol.converged else (
                    "objective increased" if cert is None else "clearance certificate failed")
                predicted = (Jreg - Jn_reg) / max(abs(Jreg), 1e-12)
                if cert is not None and not cert.ok and predicted < settings.rel_tol:
                    # at a clearance bound: the one step left is bounded by the floor radius only where
                    # the motion touches d_c, and even it would gain less than rel_tol
                    status = "converged"
                    reason = (f"at the clearance bound: the remaining step would gain {max(predicted, 0.0):.1e} "
                              f"(below {settings.rel_tol:g}) and fails the certificate at the smallest radius")
                else:
                    status, reason = "stalled", f"no acceptable step after {rejected_in_row} tries ({why})"
                break
    if accepted == 0:
        status = "fallback"
    reg = solved(current) - J
    return OptimizationResult(current, J, J0, status, reason, accepted, rejected, solver_its,
                              reg / max(abs(J), 1e-12), tuple(logs), time.perf_counter() - t0, min_clear,
                              fallbacks)


def _paper_step(cm: CollisionModel, traj: MidpointTrajectory, beta: np.ndarray, settings: OcpSettings):
    """The paper's 1-norm sensitivity constraint around traj's nodes (ends fixed)."""
    q = traj.q
    W = np.array([np.maximum(paper_weights(cm, qi), 1e-6) for qi in q])
    radius = np.array([max(cm.slack(qi) - settings.margin_m, 0.0) for qi in q]) * beta
    radius[[0, -1]] = 0.0
    lb, ub = q - radius[:, None] / W, q + radius[:, None] / W  # the 1-norm ball lies in this box
    return dict(l1_weights=W, l1_center=q, l1_radius=radius), lb, ub
