"""The whole cycle of a station with several robots at one c_e in 3D: the playback page and the MCAP.

The optimised cycle is the one the cell's coordination certified (from its schedule table); the
velocity-tuned cycle is coordinated here the same way (ecomotion.steps.playback).
"""

from ecomotion.export.cycle import cycle_parts
from ecomotion.jobs.layout import CACHE_DIR
from ecomotion.jobs.log import start_log
from ecomotion.results.io import read_table, read_trajectory, read_weld_moves
from ecomotion.station.build import load_station_part
from ecomotion.steps.coordinate import RobotInput
from ecomotion.steps.playback import cell_variants, render, tuned_parts


def main(input, output, params, log):
    start_log(log)
    optimized, tuned, n = [], [], 0
    for i, spec in enumerate(params.robots):
        k = spec["segments"]
        tu = [read_trajectory(f) for f in input.tuned[n:n + k]]
        op = [read_trajectory(f) for f in input.optimized[n:n + k]]
        n += k
        st = load_station_part(spec["station"], CACHE_DIR)
        moves = read_weld_moves(input.moves[i])
        optimized.append(RobotInput(spec["robot"], st, st.robot, cycle_parts(op, tu), moves))
        tuned.append(RobotInput(spec["robot"], st, st.robot, tuned_parts(tu), moves))
    variants, notes = cell_variants(optimized, tuned, read_table(input.schedule), params.coordination,
                                    params.clearance_m, params.c_e, params.fixed_time_s, params.takt_s)
    facts = render(params.title, optimized, optimized[0].station.environment, variants, notes, output.html,
                   output.mcap, params.fps, params.rate_hz, {"cell": params.title, "c_e": params.c_e})
    print(facts)


if "snakemake" in globals():
    main(snakemake.input, snakemake.output, snakemake.params, snakemake.log[0])  # noqa: F821
