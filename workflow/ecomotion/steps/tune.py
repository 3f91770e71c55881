"""Step (ii) of one segment and weight: the velocity-tuned motion along the planned path, and its row."""

from __future__ import annotations

import logging
from typing import TYPE_CHECKING

import numpy as np

from ..acceptance import judge
from ..dynamics.objective import Objective
from ..dynamics.trajectory import MidpointTrajectory
from ..errors import EcomotionError
from ..results.columns import TUNING_SUMMARY
from ..timing import ConvexSolveError, TimingSettings, tune_velocity

if TYPE_CHECKING:  # a segment job gets a Cell (station.build): station.station is not imported
    from ..station.station import Station

log = logging.getLogger("ecomotion")


def tune_step(station: Station, index: int, path: np.ndarray | None, c_e: float, N: int
              ) -> tuple[MidpointTrajectory | None, dict]:
    """Velocity-tune a planned path; the row's ``solver_status`` is the convex solve's own.

    ``optimal`` and ``acceptable`` (Clarabel's reduced tolerances: duality gap within
    5e-5 of the objective) are written as ok once the motion passes :func:`judge`; a
    solve that converged to neither is refused (status failed, the reason names the
    solver's status): the velocity-tuned motion is the baseline every optimised
    result is compared with, so it must be the optimum it claims to be.
    """
    robot = station.robot
    row = {"segment": index, "c_e": c_e, "method": "velocity_tuned"}
    try:
        if path is None or len(path) < 2:
            raise EcomotionError("no collision-free path (planning failed)")
        res = tune_velocity(robot.model, path, robot.qd_max, robot.u_max, station.objective(c_e), TimingSettings(N=N),
                            friction=robot.friction, rate=robot.torque_rate)
        traj = res.trajectory
        v = judge(robot, traj, station.collision_model())
        ev = res.evaluation
        row |= {"status": "ok" if v.ok else "failed", "reason": v.reason,
                "travel_time_s": ev.travel_time_s, "energy_nm2s": ev.energy_nm2s, "objective": ev.objective,
                "peak_velocity_ratio": v.velocity_ratio, "peak_torque_ratio": v.torque_ratio,
                "peak_torque_rate_ratio": v.checks["rate_ratio"],
                "min_clearance_m": v.min_clearance_m, "phases": traj.n_phases, "grid_points": res.grid_points,
                "iterations": res.iterations, "solve_time_s": res.solve_time_s, "solver_status": res.status}
        return (traj if v.ok else None), TUNING_SUMMARY.row(**row)
    except ConvexSolveError as e:
        log.error("segment %s, c_e %g: %s", index, c_e, e)
        return None, TUNING_SUMMARY.row(**row, status="failed", reason=str(e), solver_status=e.status)
    except EcomotionError as e:
        log.error("segment %s, c_e %g: %s", index, c_e, e)
        return None, TUNING_SUMMARY.row(**row, status="failed", reason=str(e), solver_status="not_solved")
