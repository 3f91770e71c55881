"""The whole cycle of a station at its allocation at takt in 3D (issue 30): the playback page (meshcat) and the
MCAP of the scene, with the motion the allocation chose for every segment (report/takt.parquet, each read from
its own job's file and checked again: ecomotion.steps.takt_motions), the approach and depart moves and the
welds' process times (ecomotion.steps.playback).
"""

from ecomotion.jobs.layout import CACHE_DIR
from ecomotion.jobs.log import start_log
from ecomotion.results.io import read_table, read_weld_moves
from ecomotion.station.build import load_station_part
from ecomotion.steps.coordinate import RobotInput
from ecomotion.steps.playback import cycle_variants, render
from ecomotion.steps.takt_motions import chosen_motions


def main(input, output, params, log):
    start_log(log)
    st = load_station_part(params.station, CACHE_DIR)
    chosen = chosen_motions(read_table(input.table), params.trajectory_keys, input.trajectories)
    moves = read_weld_moves(input.moves)
    name = params.robot
    variants, notes = cycle_variants({"takt": RobotInput(name, st, st.robot, list(chosen.parts), moves)})
    facts = render(f"{params.title}, {chosen.label}", [RobotInput(name, st, st.robot, [], moves)], st.environment,
                   variants, notes, output.html, output.mcap, params.fps, params.rate_hz,
                   {"station": params.title} | chosen.meta)
    print(facts)


if "snakemake" in globals():
    main(snakemake.input, snakemake.output, snakemake.params, snakemake.log[0])  # noqa: F821
