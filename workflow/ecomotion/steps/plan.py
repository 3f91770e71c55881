"""Step (i) of one segment: a certified collision-free path, and its row of the planning statistics."""

from __future__ import annotations

import logging
from typing import TYPE_CHECKING

import numpy as np

from ..errors import EcomotionError
from ..planning import SIMPLIFY_TIME_LIMIT_S, PathResult, PlanningTimeLimit, plan_segment
from ..results.columns import PLAN_STATS

if TYPE_CHECKING:  # a segment job gets a Cell (station.build): station.station is not imported
    from ..station.station import Station

log = logging.getLogger("ecomotion")


def plan_step(station: Station, index: int, q_start, q_end, planner: dict) -> tuple[PathResult | None, dict]:
    """The planned path (None if planning failed) and its :data:`~ecomotion.results.columns.PLAN_STATS` row."""
    cm = station.collision_model()
    row = {"segment": index, "clearance_required_m": cm.d_c}
    try:
        r = plan_segment(cm, np.asarray(q_start, float), np.asarray(q_end, float), planner)
    except EcomotionError as e:
        log.error("segment %s: %s", index, e)
        return None, PLAN_STATS.row(**row, status="failed", reason=str(e), planner=planner.get("algorithm", ""),
                                    time_limited="planning" if isinstance(e, PlanningTimeLimit) else "")
    note = (f"simplification stopped at its time limit of {planner.get('simplify_time_limit_s', SIMPLIFY_TIME_LIMIT_S):g} s"
            " (settings.planner.simplify_time_limit_s); the path is valid but not fully shortened"
            if r.time_limited else "")
    return r, PLAN_STATS.row(**row, status="ok", reason=note, vertices=len(r.vertices), straight=r.straight,
                             planner=r.planner, min_clearance_m=r.min_clearance_m, length_rad=r.length_rad,
                             checks=r.checks, planning_time_s=r.planning_time_s, simplify_time_s=r.simplify_time_s,
                             time_limited=r.time_limited)
