"""The whole cycle of a station at one c_e in 3D: the playback page (meshcat) and the MCAP of the scene.

Its optimised cycle (the velocity-tuned motion where the optimisation fell back or failed) and its
velocity-tuned cycle, each with the approach and depart moves and the welds' process times
(ecomotion.steps.playback).
"""

from ecomotion.export.cycle import cycle_parts
from ecomotion.jobs.layout import CACHE_DIR
from ecomotion.jobs.log import start_log
from ecomotion.results.io import read_trajectory, read_weld_moves
from ecomotion.station.build import load_station_part
from ecomotion.steps.coordinate import RobotInput
from ecomotion.steps.playback import render, station_variants, tuned_parts


def main(input, output, params, log):
    start_log(log)
    st = load_station_part(params.station, CACHE_DIR)
    tuned = [read_trajectory(f) for f in input.tuned]
    optimized = [read_trajectory(f) for f in input.optimized]
    moves = read_weld_moves(input.moves)
    name = params.robot
    variants, notes = station_variants(RobotInput(name, st, st.robot, cycle_parts(optimized, tuned), moves),
                                       RobotInput(name, st, st.robot, tuned_parts(tuned), moves))
    facts = render(params.title, [RobotInput(name, st, st.robot, [], moves)], st.environment, variants, notes,
                   output.html, output.mcap, params.fps, params.rate_hz, {"station": params.title, "c_e": params.c_e})
    print(facts)


if "snakemake" in globals():
    main(snakemake.input, snakemake.output, snakemake.params, snakemake.log[0])  # noqa: F821
