"""The motions the allocation at takt chose (issue 30), each read from its own job's file and checked again.

The takt table's allocation names one motion per segment (:func:`ecomotion.report.takt.allocation_choice`:
optimised or velocity tuned at a weight of the sweep, or time bounded); the export, the robot programs and
the playback of the cycle at takt all take them from here, so that they follow the allocation and refuse a
motion whose file does not say it is valid.
"""

from __future__ import annotations

from dataclasses import dataclass

import pandas as pd

from ..report.takt import allocation_choice
from ..results.io import read_trajectory
from ..results.statuses import OPTIMIZED_VALID, TUNED_VALID

VALID = {"optimized": OPTIMIZED_VALID, "velocity_tuned": TUNED_VALID, "time_bounded": OPTIMIZED_VALID}


@dataclass(frozen=True)
class ChosenMotions:
    """The allocation's status (optimal, best_found, infeasible: its fastest choice; no_takt, incomplete:
    no motions) and its motions as (segment, method, trajectory) in cycle order, as the cycle builders take
    them (:func:`ecomotion.export.cycle.cycle_parts`)."""

    status: str
    parts: tuple
    c_e: dict  # segment (str) -> weight of a motion of the sweep
    time_bound_s: dict  # segment (str) -> bound of a time-bounded motion [s]

    @property
    def meta(self) -> dict:
        return {"allocation_status": self.status, "c_e": dict(self.c_e), "time_bound_s": dict(self.time_bound_s)}

    @property
    def label(self) -> str:
        """How a file or page names this cycle."""
        return "allocation at takt" + ("" if self.status in ("optimal",) else f" ({self.status})")


def chosen_motions(table: pd.DataFrame, keys: list, files: list) -> ChosenMotions:
    """The allocation of the takt table ``table`` (report/takt.parquet) read from ``files``, the trajectory file
    of every motion key (method, segment, c_e or bound: ``keys``, as the rule's params name them). A chosen
    motion whose file does not hold a valid motion of its method raises ValueError naming the file."""
    by_key = {(m, int(k), float(v)): f for (m, k, v), f in zip(keys, files)}
    status, choice = allocation_choice(table)
    parts = []
    for k, method, v in choice:
        f = by_key.get((method, k, float(v)))
        if f is None:
            raise ValueError(f"the allocation chose seg{k:02d} {method} at {v:g}, which is not among the run's motions")
        traj, meta = read_trajectory(f)
        if traj is None or meta.get("status") not in VALID[method]:
            raise ValueError(f"{f}: status: '{meta.get('status')}' is not a valid {method} motion, but the "
                             "allocation at takt chose it")
        parts.append((k, method, traj))
    return ChosenMotions(status, tuple(parts), {str(k): v for k, m, v in choice if m != "time_bounded"},
                         {str(k): v for k, m, v in choice if m == "time_bounded"})
