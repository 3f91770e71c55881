"""Step (iii) of one segment and weight: the optimised motion from the velocity-tuned start, and its row.

:func:`ocp_step` is the lead's (moved here from ``pipeline.py`` unchanged): the trust-region
optimisation (:mod:`ecomotion.ocp`), the stretch to the limits and the verdict
(:mod:`ecomotion.acceptance`), and the fallback to the verified start.
"""

from __future__ import annotations

import dataclasses
import logging
from typing import TYPE_CHECKING

from ..acceptance import OPTIMIZED_LIMIT_TOL, judge, stretch_to_limits
from ..dynamics.friction import exact_torques
from ..dynamics.objective import evaluate
from ..dynamics.trajectory import MidpointTrajectory
from ..errors import EcomotionError
from ..ocp import OcpSettings, cached_solver, optimize
from ..ocp.trust_region import problem_for, solver_options

if TYPE_CHECKING:  # a segment job gets a Cell (station.build): station.station is not imported
    from ..station.station import Station

log = logging.getLogger("ecomotion")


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
    objective = st.objective(c_e)
    row = {"segment": index, "c_e": c_e, "method": "optimized"}
    iters: list[dict] = []
    try:
        if start is None:
            raise EcomotionError("no verified velocity-tuned trajectory to start from")
        res = None
        try:
            solver = cached_solver(robot.model, problem_for(robot, start.n_phases, N, settings, objective),
                                   cache_dir=cache_dir, method=settings.method, options=solver_options(settings))
            res = optimize(solver, cm, start, objective, settings)
            iters = [dataclasses.asdict(x) for x in res.log]
            # the NLP's Coulomb friction is smooth: the torques of the exact model are the ones checked and written
            traj, status, reason = exact_torques(robot.model, res.trajectory, robot.friction), res.status, res.reason
        except (EcomotionError, RuntimeError, ValueError) as e:  # casadi raises RuntimeError
            traj, status, reason = start, "fallback", f"optimisation failed: {e}"
        J0 = evaluate(start, objective).objective
        stretch, v = 1.0, None
        if status != "fallback":
            traj, stretch = stretch_to_limits(robot.model, traj, robot.qd_max, robot.u_max, friction=robot.friction,
                                              rate=robot.torque_rate)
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
                "peak_torque_rate_ratio": v.checks["rate_ratio"],
                "min_clearance_m": v.min_clearance_m, "phases": traj.n_phases,
                "iterations": res.iterations if res else 0, "rejected": res.rejected if res else 0,
                "solver_iterations": res.solver_iterations if res else 0,
                "regularization_share": res.regularization_share if res and status != "fallback" else 0.0,
                "solve_time_s": res.solve_time_s if res else 0.0, "stretch": stretch}
        return traj, iters, row
    except EcomotionError as e:
        log.error("segment %s, c_e %g: %s", index, c_e, e)
        return None, iters, row | {"status": "failed", "reason": str(e)}
