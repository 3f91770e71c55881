"""Whether a run's stations are complete: the summary printed at the end of a run and its exit status.

A station (and scenario) is complete when every segment has a verified
trajectory for every energy weight and method, i.e. no row of its
``report/segments.parquet`` is ``failed`` (a fallback is complete: it is the
verified velocity-tuned motion) and every approach and depart move at the welds
(``approach_moves/moves.parquet``) is verified; and no motion is refused by its tracked clearance
(settings.tracking.on_violation refuse, ``report/tracking.parquet``). :func:`summarize` turns the tables of the
stations a run reported into a few lines, one per incomplete station; the
Snakefile prints them and ends the run with a non-zero status unless the
config allows incomplete stations (``allow_incomplete``).
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING

if TYPE_CHECKING:  # the tables are read at the run's end: the Snakemake process loads no pandas to read the workflow
    import pandas as pd

from ..results.io import read_table
from .layout import PATHS

SHOWN = 3  # failed segments named per station; the rest are counted


@dataclass(frozen=True)
class StationOutcome:
    """The failed segments of one station and scenario."""

    label: str  # "<station>/<scenario>"
    segments: int
    failed: tuple[tuple[int, str], ...]  # (segment index, one-line description) per failed segment
    failed_moves: tuple[str, ...] = ()  # one-line description per failed approach or depart move
    refused: tuple[str, ...] = ()  # per weight and controller with refused motions (settings.tracking)

    @property
    def complete(self) -> bool:
        return not self.failed and not self.failed_moves and not self.refused

    def line(self) -> str:
        refused = (f"ecomotion: refused: {self.label}: motions whose tracked clearance falls below "
                   f"settings.tracking.min_clearance_m: {'; '.join(self.refused)}")
        if not self.failed and not self.failed_moves:
            return refused
        return self._incomplete() + ("\n" + refused if self.refused else "")

    def _incomplete(self) -> str:
        items = [d for _, d in self.failed] + list(self.failed_moves)
        shown = "; ".join(items[:SHOWN])
        more = f"; and {len(items) - SHOWN} more" if len(items) > SHOWN else ""
        what = f"{len(self.failed)} of {self.segments} segments" if self.failed else ""
        if self.failed_moves:
            what += (" and " if what else "") + f"{len(self.failed_moves)} approach/depart moves"
        return f"ecomotion: incomplete: {self.label}: {what} have no trajectory: {shown}{more}"


def station_outcome(label: str, segments: pd.DataFrame, plans: pd.DataFrame | None = None,
                    moves: pd.DataFrame | None = None) -> StationOutcome:
    """From a station's segments table (and its plan summary, for the planner's own reasons, and its
    approach/depart table)."""
    missing = segments["status"].eq("failed") | segments["travel_time_s"].isna()
    plan = plans.set_index("segment") if plans is not None and len(plans) else None
    failed = []
    for seg, rows in segments[missing].groupby("segment", sort=True):
        total = int((segments["segment"] == seg).sum())
        first = rows.iloc[0]
        reason = str(first["reason"] or "failed")
        if plan is not None and seg in plan.index and plan.loc[seg, "status"] == "failed":
            reason = f"planning failed: {plan.loc[seg, 'reason']}"
        reason = " ".join(reason.split())
        reason = reason if len(reason) <= 160 else reason[:157] + "..."
        failed.append((int(seg), f"seg{int(seg):02d} ({first['start']} -> {first['end']}, {len(rows)} of {total} "
                                 f"trajectories): {reason}"))
    bad_moves = ()
    if moves is not None and len(moves):
        bad = moves[~moves["status"].eq("ok")]
        bad_moves = tuple(f"{r['weld']} {r['move']}: {' '.join(str(r['reason']).split())[:160]}"
                          for _, r in bad.iterrows())
    return StationOutcome(label, int(segments["segment"].nunique()), tuple(failed), bad_moves)


def refused_motions(tracking: pd.DataFrame) -> tuple[str, ...]:
    """From a station's tracking table (report/tracking.parquet): one item per weight and controller with
    refused motions (settings.tracking.on_violation refuse)."""
    if "refused" not in tracking:
        return ()
    bad = tracking[tracking["refused"] > 0]
    return tuple(f"c_e {r['c_e']:g} {r['controller']}: {int(r['refused'])} of {int(r['segments'])} segments (worst "
                 f"seg{int(r['worst_segment']):02d}, {1e3 * r['worst_clearance_m']:.1f} mm)" for _, r in bad.iterrows())


def read_outcome(label: str, segments_file: str | Path, plans_file: str | Path | None = None,
                 moves_file: str | Path | None = None, tracking_file: str | Path | None = None) -> StationOutcome | None:
    """The outcome of a station from its report files; None if the run did not report it."""
    if not Path(segments_file).exists():
        return None
    plans = read_table(plans_file) if plans_file is not None and Path(plans_file).exists() else None
    moves = read_table(moves_file) if moves_file is not None and Path(moves_file).exists() else None
    out = station_outcome(label, read_table(segments_file), plans, moves)
    if tracking_file is not None and Path(tracking_file).exists():
        out = replace(out, refused=refused_motions(read_table(tracking_file)))
    return out


def summarize(outcomes: list[StationOutcome | None]) -> list[str]:
    """One line per incomplete station and a last line saying so; empty when every station is complete."""
    bad = [o for o in outcomes if o is not None and not o.complete]
    if not bad:
        return []
    n = len(bad)
    return [o.line() for o in bad] + [f"ecomotion: {n} station{'s' if n > 1 else ''} incomplete "
                                      "(set allow_incomplete: true in the config to end such runs with status 0)"]


def run_summary(stations) -> list[str]:
    """:func:`summarize` over the (station, scenario) pairs of a run, from their report files."""
    return summarize([read_outcome(f"{station}/{scenario}",
                                   PATHS["report_station"]["segments"].format(station=station, scenario=scenario),
                                   PATHS["collect_plans"]["table"].format(station=station, scenario=scenario),
                                   PATHS["approach_moves"]["table"].format(station=station, scenario=scenario),
                                   PATHS["report_tracking"]["table"].format(station=station, scenario=scenario))
                      for station, scenario in stations])
