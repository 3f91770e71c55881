"""The robot programs of one cycle of a station: built from its motions, written, read back and replayed.

A weight's cycle (export_program) and the allocation at takt (program_takt) go through the same
:func:`cycle_programs`: the station's blocks (:func:`ecomotion.export.timeline.station_cycle`), every
format the robot has written and checked (:func:`ecomotion.export.program.export_programs`), or, when there
is no cycle to write, every format refused with the reason.
"""

from __future__ import annotations

from pathlib import Path

from ..export.program import Info, Settings, export_programs, refused_rows, summary
from ..export.replay import Context
from ..export.timeline import station_cycle, timeline
from ..results.io import write_text


def cycle_programs(st, parts: list, moves: dict, names: list, formats, program: dict, folder: str | Path,
                   info: Info, starts=None, why: str = "") -> tuple[list[dict], str]:
    """(REPLAY rows, replay.txt) of the cycle of ``parts`` ((segment, method, trajectory) in cycle order) with
    the weld ``moves``; ``starts``: a cell robot's block starts from its schedule; ``why``: a reason not to
    write any cycle (a cell robot without a schedule, no allocation at takt): then every format is refused with
    it, as with the station's own reason when a segment has no motion."""
    cycle = None
    if not why:
        cycle, why = station_cycle(st.name, st, parts, moves, names)
    if cycle is None:
        rows, lines = refused_rows(formats, info.c_e, st.name, why), [f"every format refused: {why}"]
        Path(folder).mkdir(parents=True, exist_ok=True)
        write_text(f"no program: {why}\n", Path(folder) / "REFUSED.txt")
    else:
        rows, lines = export_programs(Context.of_station(st), timeline(cycle, starts), formats,
                                      Settings.of(program), folder, info)
    return rows, summary(info.title, info.c_e, rows, lines, info.plan)
