"""The robot programs of a station's cycle at its allocation at takt (issue 30): the motion the allocation
chose for every segment (report/takt.parquet, each read from its own job's file and checked again:
ecomotion.steps.takt_motions), then the same formats, read-back and replay as a weight's programs
(export_program); a takt that cannot be met writes its fastest choice (the header says infeasible), no
allocation (no takt, incomplete) refuses every format.
"""

import math

from ecomotion.export.program import Info
from ecomotion.jobs.layout import CACHE_DIR
from ecomotion.jobs.log import start_log
from ecomotion.results.columns import REPLAY
from ecomotion.results.io import read_table, read_weld_moves, write_rows, write_text
from ecomotion.sequencing.record import cycle_names
from ecomotion.station.build import load_station_part
from ecomotion.steps.programs import cycle_programs
from ecomotion.steps.takt_motions import chosen_motions


def main(input, output, params, log):
    start_log(log)
    st = load_station_part(params.station, CACHE_DIR)
    chosen = chosen_motions(read_table(input.table), params.trajectory_keys, input.trajectories)
    why = "" if chosen.parts else f"{st.name}: no allocation at takt ({chosen.status}; see report/takt.txt)"
    info = Info(params.title, math.nan, tuple(st.robot.joint_names), dict(params.locked_deg), dict(params.tool),
                plan=chosen.label)
    rows, text = cycle_programs(st, list(chosen.parts), read_weld_moves(input.moves),
                                cycle_names(input.sequence, params.names), params.formats, params.program,
                                output.files, info, why=why)
    write_rows(REPLAY, rows, output.replay, meta={"station": params.title, "plan": chosen.label,
                                                   "formats": list(params.formats)} | chosen.meta)
    write_text(text, output.text)
    print(text)


if "snakemake" in globals():
    main(snakemake.input, snakemake.output, snakemake.params, snakemake.log[0])  # noqa: F821
