"""Step (iii) at a bounded travel time: a segment's least electrical energy within T (issue 30).

Where a segment's time-energy front from the weight sweep has a wide gap (:mod:`ecomotion.report.takt_points`),
:func:`time_bound_step` solves the segment once more: the least electrical energy E_el (the drive model's,
:mod:`ecomotion.dynamics.energy`) subject to the travel time t <= T. It is the trust-region iteration of
every optimised motion (:func:`ecomotion.ocp.optimize`, the same regularisation, clearance rows, wrist
bounds and torque-rate rows) on the electrical objective J = t + c_el E_el with the bound t_f <= T
(:class:`ecomotion.ocp.time_bound.TravelTimeBound`), started from the gap's faster neighbour (a verified
motion that meets the bound). Where the bound binds, the time term is the constant T and the solve is
min E_el at t = T whatever c_el; c_el (``price_s_per_j``) only decides that the bound binds: the solve
trades a second for 1 / c_el joules, and the caller sets c_el to 100 over the gap's own slope (the
neighbours' energy difference over their time difference), so that the bound binds wherever the least
energy still falls at a hundredth of the rate it falls across the gap.

The result passes the acceptance of every optimised motion (:func:`ecomotion.acceptance.stretch_to_limits`,
:func:`ecomotion.acceptance.judge` with the optimised tolerance) and must improve on its start in J; a
stretch that takes it past T keeps it (the front takes it at its real time; ``within_bound`` says so).
Status: the iteration's (converged, max_iterations, stalled: a new verified point), ``fallback`` (nothing
better than the start was verified: no new point, no trajectory) or ``failed``.
"""

from __future__ import annotations

import dataclasses
import logging
import math
from typing import TYPE_CHECKING

from ..acceptance import OPTIMIZED_LIMIT_TOL, judge, stretch_to_limits
from ..dynamics.energy import electrical_energy
from ..dynamics.friction import exact_torques
from ..dynamics.objective import Objective, evaluate
from ..dynamics.trajectory import MidpointTrajectory
from ..errors import EcomotionError
from ..ocp import OcpSettings, cached_solver, optimize
from ..ocp.time_bound import TravelTimeBound
from ..ocp.trust_region import problem_for, solver_options
from ..results.statuses import OPTIMIZED_VALID

if TYPE_CHECKING:
    from ..station.station import Station

log = logging.getLogger("ecomotion")

#: the statuses of a new verified point
TIME_BOUND_VALID = OPTIMIZED_VALID


def interpolated_energy(point: dict, t_s: float) -> float:
    """The front's linear interpolation at ``t_s`` between a point's neighbours (``point``: the
    faster_/slower_ travel_time_s and electrical_energy_j of :func:`ecomotion.report.takt_points.refine_points`,
    clipped to the gap) [J]."""
    ta, tb = point["faster_travel_time_s"], point["slower_travel_time_s"]
    ea, eb = point["faster_electrical_energy_j"], point["slower_electrical_energy_j"]
    return float(ea + (eb - ea) * (min(max(t_s, ta), tb) - ta) / (tb - ta))


def time_bound_step(st: Station, index: int, start: MidpointTrajectory | None, point: dict, N: int,
                    cache_dir: str, settings: OcpSettings = OcpSettings()
                    ) -> tuple[MidpointTrajectory | None, list[dict], dict]:
    """(the verified motion or None, the iteration log, its :data:`~ecomotion.results.takt_columns.TAKT_POINT`
    row) of one point of :func:`ecomotion.report.takt_points.refine_points` (its time_bound_s, price_s_per_j,
    its neighbours); see the module doc."""
    robot = st.robot
    time_bound_s, price_s_per_j = float(point["time_bound_s"]), float(point["price_s_per_j"])
    row = {k: point[k] for k in ("time_bound_s", "gap_s", "start_method", "start_c_e", "price_s_per_j",
                                 "slower_travel_time_s", "slower_electrical_energy_j")}
    row |= {"segment": index, "kind": point.get("kind", "gap"), "valid": False, "within_bound": False}
    iters: list[dict] = []
    try:
        if start is None:
            raise EcomotionError("no verified motion to start from")
        if robot.motors is None:
            raise EcomotionError("the robot has no motor data: no electrical energy to minimise")
        if not start.duration <= time_bound_s:
            raise EcomotionError(f"the start takes {start.duration:.6f} s, more than the bound {time_bound_s:.6f} s")
        if not (math.isfinite(price_s_per_j) and price_s_per_j > 0):
            raise EcomotionError(f"price_s_per_j must be positive, got {price_s_per_j}")
        cm = st.collision_model()
        objective = Objective(c_el=float(price_s_per_j), motors=robot.motors)
        e0 = electrical_energy(robot.motors, start).electrical_energy_j
        row |= {"start_travel_time_s": start.duration, "start_electrical_energy_j": e0}
        solver = cached_solver(robot.model, problem_for(robot, start.n_phases, N, settings, objective),
                               cache_dir=cache_dir, method=settings.method, options=solver_options(settings))
        res = optimize(TravelTimeBound(solver, time_bound_s), cm, start, objective, settings)
        iters = [dataclasses.asdict(x) for x in res.log]
        row |= {"iterations": res.iterations, "rejected": res.rejected, "solver_iterations": res.solver_iterations,
                "solve_time_s": res.solve_time_s}
        if res.status == "fallback":
            return None, iters, row | {"status": "fallback", "reason": f"no step better than the start: {res.reason}"}
        traj = exact_torques(robot.model, res.trajectory, robot.friction)
        traj, stretch = stretch_to_limits(robot.model, traj, robot.qd_max, robot.u_max, friction=robot.friction,
                                          rate=robot.torque_rate)
        v = judge(robot, traj, cm, OPTIMIZED_LIMIT_TOL)
        J0, J = evaluate(start, objective).objective, evaluate(traj, objective).objective
        if v.ok and J > J0:
            v = dataclasses.replace(v, ok=False, reason="worse than its start after retiming")
        row |= {"stretch": stretch}
        if not v.ok:
            log.warning("time-bounded motion rejected: %s", v.reason)
            return None, iters, row | {"status": "fallback", "reason": f"the motion failed verification: {v.reason}"}
        e = electrical_energy(robot.motors, traj).electrical_energy_j
        row |= {"status": res.status, "reason": res.reason, "valid": True, "travel_time_s": traj.duration,
                "within_bound": bool(traj.duration <= time_bound_s), "electrical_energy_j": e,
                "interpolated_energy_j": interpolated_energy(point, traj.duration),
                "peak_velocity_ratio": v.velocity_ratio, "peak_torque_ratio": v.torque_ratio,
                "peak_torque_rate_ratio": v.checks["rate_ratio"], "min_clearance_m": v.min_clearance_m}
        return traj, iters, row
    except (EcomotionError, RuntimeError, ValueError) as e:  # casadi raises RuntimeError
        log.error("segment %s, time bound %g s: %s", index, time_bound_s, e)
        return None, iters, row | {"status": "failed", "reason": str(e)}
