"""The robot programs of a station's whole cycle at one weight (travel, approach, weld dwell, depart; a
cell's robot with the waits of its schedule): RAPID, URScript and ROS 2 as the robot has them, each
read back, replayed by its controller model and checked against the planned cycle (replay.parquet,
replay.txt); a refused format's files end in .refused (docs/programs.md).
"""

from ecomotion.export.cycle import cycle_parts
from ecomotion.export.program import Info
from ecomotion.export.timeline import schedule_starts
from ecomotion.jobs.layout import CACHE_DIR
from ecomotion.jobs.log import start_log
from ecomotion.results.columns import REPLAY
from ecomotion.results.io import read_table, read_trajectory, read_weld_moves, write_rows, write_text
from ecomotion.sequencing.record import cycle_names
from ecomotion.station.build import load_station_part
from ecomotion.steps.programs import cycle_programs


def main(input, output, params, log):
    start_log(log)
    st = load_station_part(params.station, CACHE_DIR)
    parts = cycle_parts([read_trajectory(f) for f in input.optimized], [read_trajectory(f) for f in input.tuned])
    starts, why = None, ""
    if params.robot:  # one robot of a cell: its blocks where the cell's schedule puts them
        sched = [r for r in read_table(input.schedule[0]).to_dict("records") if r["robot"] == params.robot]
        if sched:
            starts = schedule_starts(sched, params.robot)
        else:
            why = f"{st.name}: the cell's coordination has no schedule at this weight (see its coordination.txt)"
    info = Info(params.title, params.c_e, tuple(st.robot.joint_names), dict(params.locked_deg), dict(params.tool))
    rows, text = cycle_programs(st, parts, read_weld_moves(input.moves), cycle_names(input.sequence, params.names),
                                params.formats, params.program, output.files, info, starts, why)
    write_rows(REPLAY, rows, output.replay, meta={"station": params.title, "c_e": params.c_e,
                                                   "formats": list(params.formats)})
    write_text(text, output.text)
    print(text)


if "snakemake" in globals():
    main(snakemake.input, snakemake.output, snakemake.params, snakemake.log[0])  # noqa: F821
