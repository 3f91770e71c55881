"""The three steps of one segment as functions returning (result, summary row), as the jobs run them.

Each step catches the project's own errors and reports them in its row
(status and reason) instead of raising, so a fault in one segment never sinks
the others; nothing is marked valid that :func:`ecomotion.verdict.judge` did
not pass. The workflow scripts only read inputs, call these and write.
"""

from __future__ import annotations

import dataclasses
import logging

import numpy as np

from .errors import EcomotionError
from .ocp import OcpSettings, cached_solver, optimize
from .ocp.trust_region import problem_for, solver_options
from .planning import SIMPLIFY_TIME_LIMIT_S, PathResult, PlanningTimeLimit, plan_segment
from .retime import stretch_to_limits
from .station import Station
from .timing import ConvexSolveError, TimingSettings, tune_velocity
from .trajectory import MidpointTrajectory, Objective, evaluate
from .verdict import OPTIMIZED_LIMIT_TOL, judge

log = logging.getLogger("ecomotion")


def plan_step(st: Station, index: int, q_start, q_end, planner: dict) -> tuple[PathResult | None, dict]:
    cm = st.collision_model()
    row = {"segment": index, "clearance_required_m": cm.d_c}
    try:
        r = plan_segment(cm, np.asarray(q_start, float), np.asarray(q_end, float), planner)
    except EcomotionError as e:
        log.error("segment %s: %s", index, e)
        return None, row | {"status": "failed", "reason": str(e), "vertices": 0, "straight": False,
                            "planner": planner.get("algorithm", ""), "min_clearance_m": np.nan,
                            "length_rad": np.nan, "checks": 0, "planning_time_s": np.nan,
                            "simplify_time_s": np.nan, "time_limited": "planning" if isinstance(e, PlanningTimeLimit) else ""}
    note = (f"simplification stopped at its time limit of {planner.get('simplify_time_limit_s', SIMPLIFY_TIME_LIMIT_S):g} s"
            " (settings.planner.simplify_time_limit_s); the path is valid but not fully shortened"
            if r.time_limited else "")
    return r, row | {"status": "ok", "reason": note, "vertices": len(r.vertices), "straight": r.straight,
                     "planner": r.planner, "min_clearance_m": r.min_clearance_m, "length_rad": r.length_rad,
                     "checks": r.checks, "planning_time_s": r.planning_time_s, "simplify_time_s": r.simplify_time_s,
                     "time_limited": r.time_limited}


def tune_step(st: Station, index: int, path: np.ndarray | None, c_e: float, N: int
              ) -> tuple[MidpointTrajectory | None, dict]:
    """Velocity-tune a planned path; the row's ``solver_status`` is the convex solve's own.

    ``optimal`` and ``acceptable`` (Clarabel's reduced tolerances: duality gap within
    5e-5 of the objective) are written as ok once the motion passes :func:`judge`; a
    solve that converged to neither is refused (status failed, the reason names the
    solver's status): the velocity-tuned motion is the baseline every optimised
    result is compared with, so it must be the optimum it claims to be.
    """
    robot = st.robot
    row = {"segment": index, "c_e": c_e, "method": "velocity_tuned"}
    try:
        if path is None or len(path) < 2:
            raise EcomotionError("no collision-free path (planning failed)")
        res = tune_velocity(robot.model, path, robot.qd_max, robot.u_max, Objective(c_e=c_e), TimingSettings(N=N))
        traj = res.trajectory
        v = judge(robot, traj, st.collision_model())
        ev = res.evaluation
        row |= {"status": "ok" if v.ok else "failed", "reason": v.reason,
                "travel_time_s": ev.travel_time_s, "energy_nm2s": ev.energy_nm2s, "objective": ev.objective,
                "peak_velocity_ratio": v.velocity_ratio, "peak_torque_ratio": v.torque_ratio,
                "min_clearance_m": v.min_clearance_m, "phases": traj.n_phases, "grid_points": res.grid_points,
                "iterations": res.iterations, "solve_time_s": res.solve_time_s, "solver_status": res.status}
        return (traj if v.ok else None), row
    except ConvexSolveError as e:
        log.error("segment %s, c_e %g: %s", index, c_e, e)
        return None, row | {"status": "failed", "reason": str(e), "solver_status": e.status}
    except EcomotionError as e:
        log.error("segment %s, c_e %g: %s", index, c_e, e)
        return None, row | {"status": "failed", "reason": str(e), "solver_status": "not_solved"}


def ocp_step(st: Station, index: int, start: MidpointTrajectory | None, c_e: float, N: int, cache_dir: str,
             settings: OcpSettings = OcpSettings()) -> tuple[MidpointTrajectory | None, list[dict], dict]:
    """Optimise from a verified velocity-tuned start; falls back to the start where that fails.

    The optimised motion is stretched in time where a dense check still finds a limit exceeded
    (a safety net: the torques are limited at both ends of every interval already), verified
    with the optimised tolerance (:data:`OPTIMIZED_LIMIT_TOL`), and kept only if it is no worse
    in the user's objective than the start. The row says the iteration's status as it ended
    (``converged``, ``max_iterations``, ``stalled``) or ``fallback`` with the reason.
    """
    robot, cm = st.robot, st.collision_model()
    objective = Objective(c_e=c_e)
    row = {"segment": index, "c_e": c_e, "method": "optimized"}
    iters: list[dict] = []
    try:
        if start is None:
            raise EcomotionError("no verified velocity-tuned trajectory to start from")
        res = None
        try:
            solver = cached_solver(robot.model, problem_for(robot, start.n_phases, N, settings),
                                   cache_dir=cache_dir, method=settings.method, options=solver_options(settings))
            res = optimize(solver, cm, start, objective, settings)
            iters = [dataclasses.asdict(x) for x in res.log]
            traj, status, reason = res.trajectory, res.status, res.reason
        except (EcomotionError, RuntimeError, ValueError) as e:  # casadi raises RuntimeError
            traj, status, reason = start, "fallback", f"optimisation failed: {e}"
        J0 = evaluate(start, objective).objective
        stretch, v = 1.0, None
        if status != "fallback":
            traj, stretch = stretch_to_limits(robot.model, traj, robot.qd_max, robot.u_max)
            v = judge(robot, traj, cm, OPTIMIZED_LIMIT_TOL)
            if v.ok and evaluate(traj, objective).objective > J0:
                v = dataclasses.replace(v, ok=False, reason="worse than the velocity-tuned start after retiming")
            if not v.ok:
                log.warning("optimised trajectory rejected: %s", v.reason)
                traj, status, reason, v = start, "fallback", f"optimised motion failed verification: {v.reason}", None
        if v is None:  # the fallback: the velocity-tuned start, verified again here
            v = judge(robot, traj, cm)
        if not v.ok:
            raise EcomotionError(f"no verified trajectory: {v.reason}")
        ev = evaluate(traj, objective, robot.qd_max, robot.u_max)
        row |= {"status": status, "reason": reason, "travel_time_s": ev.travel_time_s,
                "energy_nm2s": ev.energy_nm2s, "objective": ev.objective, "start_objective": J0,
                "peak_velocity_ratio": v.velocity_ratio, "peak_torque_ratio": v.torque_ratio,
                "min_clearance_m": v.min_clearance_m, "phases": traj.n_phases,
                "iterations": res.iterations if res else 0, "rejected": res.rejected if res else 0,
                "solver_iterations": res.solver_iterations if res else 0,
                "regularization_share": res.regularization_share if res and status != "fallback" else 0.0,
                "solve_time_s": res.solve_time_s if res else 0.0, "stretch": stretch}
        return traj, iters, row
    except EcomotionError as e:
        log.error("segment %s, c_e %g: %s", index, c_e, e)
        return None, iters, row | {"status": "failed", "reason": str(e)}
