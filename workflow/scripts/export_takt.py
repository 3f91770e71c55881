"""The cycle at the allocation at takt (issue 30), sampled at 250 Hz: MCAP (Foxglove) and Parquet.

Every segment's chosen motion (report/takt.parquet), back to back in cycle order, read from its own
trajectory file (a time-bounded one: solve_takt_point's) and its status checked again; a takt that cannot be met exports the fastest choice (the
metadata's status says infeasible); without an allocation (no takt, incomplete) no segment is exported.
"""

from ecomotion.export.cycle import cycle_samples, write_mcap
from ecomotion.jobs.layout import CACHE_DIR
from ecomotion.jobs.log import start_log
from ecomotion.report.takt import allocation_choice
from ecomotion.results.io import read_table, read_trajectory, write_table
from ecomotion.results.statuses import OPTIMIZED_VALID, TUNED_VALID
from ecomotion.station.build import load_station_part

VALID = {"optimized": OPTIMIZED_VALID, "velocity_tuned": TUNED_VALID, "time_bounded": OPTIMIZED_VALID}


def main(input, output, params, log):
    start_log(log)
    robot = load_station_part(params.station, CACHE_DIR).robot
    files = {(m, int(k), float(ce)): f for (m, k, ce), f in zip(params.trajectory_keys, input.trajectories)}
    status, choice = allocation_choice(read_table(input.table))
    parts = []
    for k, method, ce in choice:
        traj, meta = read_trajectory(files[(method, k, ce)])
        if traj is None or meta.get("status") not in VALID[method]:
            raise ValueError(f"{files[(method, k, ce)]}: status: '{meta.get('status')}' is not a valid "
                             f"{method} motion, but the allocation of {input.table} chose it")
        parts.append((k, method, traj))
    samples, meta = cycle_samples(robot, parts, params.rate_hz)
    meta |= {"station": params.title, "allocation_status": status,
             "c_e": {str(k): ce for k, m, ce in choice if m != "time_bounded"},
             "time_bound_s": {str(k): tb for k, m, tb in choice if m == "time_bounded"}}
    write_table(samples, output.samples, meta=meta)
    write_mcap(samples, robot.joint_names, output.mcap, meta)
    print(f"{output.mcap}: allocation {status}, {len(parts)} segments, {meta['duration_s']:.3f} s")


if "snakemake" in globals():
    main(snakemake.input, snakemake.output, snakemake.params, snakemake.log[0])  # noqa: F821
