"""The cycle at the allocation at takt (issue 30), sampled at 250 Hz: MCAP (Foxglove) and Parquet.

Every segment's chosen motion (report/takt.parquet), back to back in cycle order, read from its own
trajectory file (a time-bounded one: solve_takt_point's) and its status checked again
(ecomotion.steps.takt_motions); a takt that cannot be met exports the fastest choice (the metadata's
status says infeasible); without an allocation (no takt, incomplete) no segment is exported.
"""

from ecomotion.export.cycle import cycle_samples, write_mcap
from ecomotion.jobs.layout import CACHE_DIR
from ecomotion.jobs.log import start_log
from ecomotion.results.io import read_table, write_table
from ecomotion.station.build import load_station_part
from ecomotion.steps.takt_motions import chosen_motions


def main(input, output, params, log):
    start_log(log)
    robot = load_station_part(params.station, CACHE_DIR).robot
    chosen = chosen_motions(read_table(input.table), params.trajectory_keys, input.trajectories)
    samples, meta = cycle_samples(robot, list(chosen.parts), params.rate_hz)
    meta |= {"station": params.title} | chosen.meta
    write_table(samples, output.samples, meta=meta)
    write_mcap(samples, robot.joint_names, output.mcap, meta)
    print(f"{output.mcap}: allocation {chosen.status}, {len(chosen.parts)} segments, {meta['duration_s']:.3f} s")


if "snakemake" in globals():
    main(snakemake.input, snakemake.output, snakemake.params, snakemake.log[0])  # noqa: F821
