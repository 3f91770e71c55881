"""A cell's robots at takt (issue 30): each robot's allocation on its fronts, coordinated and certified, the
budgets tightened by the waits until the cell meets the takt; against the best single weight's cell."""

import pandas as pd

from ecomotion.jobs.layout import CACHE_DIR
from ecomotion.jobs.log import start_log
from ecomotion.report.figures import gantt_figure
from ecomotion.report.takt import fixed_parts, motion_key
from ecomotion.results.columns import CELL, CELL_SCHEDULE, CELL_TAKT
from ecomotion.results.io import read_weld_moves, read_table, read_trajectory, write_rows, write_text
from ecomotion.station.build import load_station_part
from ecomotion.steps.takt_cell import RobotFronts, best_single_weight, cell_at_takt, format_cell_takt, takt_rows


def main(input, output, params, log):
    start_log(log)
    robots, n, stations = [], 0, {}
    for i, (spec, keys) in enumerate(zip(params.robots, params.trajectory_keys)):
        st = load_station_part(spec["station"], CACHE_DIR)
        files = input.trajectories[n:n + len(keys)]
        n += len(keys)
        fronts = read_table(input.fronts[i])
        wanted = {motion_key(r) for _, r in fronts[fronts["on_front"]].iterrows()}
        trajs = {(m, int(k), float(c)): read_trajectory(f)[0] for (m, k, c), f in zip(keys, files)
                 if (m, int(k), float(c)) in wanted}
        stations[spec["robot"]] = read_table(input.stations[i])
        fx = fixed_parts(stations[spec["robot"]])
        robots.append(RobotFronts(spec["robot"], st, st.robot, fronts, fx.approach_depart_s, fx.process_s,
                                  read_weld_moves(input.moves[i]), trajs))
    c = params.coordination
    ct = cell_at_takt(robots, params.clearance_m, params.takt, params.fixed_time_s, c["resolution_s"],
                      c["time_limit_s"])
    single = best_single_weight([read_table(f) for f in input.cells], stations, params.takt)
    rows = takt_rows(ct, single, params.takt)
    write_rows(CELL_TAKT, rows, output.takt, meta={"cell": params.title})
    ok = ct.result is not None and ct.result.ok
    write_rows(CELL, ct.result.rows["cell"] if ct.result is not None else [], output.cell)
    write_rows(CELL_SCHEDULE, ct.result.rows["schedule"] if ok else [], output.schedule)
    text = format_cell_takt(params.title, rows)
    write_text(text + "\n", output.text)
    print(text)
    sched = pd.DataFrame(ct.result.rows["schedule"] if ok else [], columns=CELL_SCHEDULE.names)
    gantt_figure(sched, f"{params.title} at the takt of {params.takt:g} s: {ct.status}", output.png.removesuffix(".png"))


if "snakemake" in globals():
    main(snakemake.input, snakemake.output, snakemake.params, snakemake.log[0])  # noqa: F821
