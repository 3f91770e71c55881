"""Velocity-tune one segment's path for one energy weight (step ii) and write trajectory and summary.

The result is verified (dense limits, midpoint equations, continuous clearance
certificate) before it is written with status ok; a failed plan or solve
still writes its outputs with the status and the reason.
"""

import pandas as pd

from ecomotion import jobs
from ecomotion.io import path_vertices, read_meta, read_table, trajectory_frame, write_table
from ecomotion.pipeline import tune_step
from ecomotion.station import load_station


def main(input, output, params, log):
    jobs.start_log(log)
    p = params.timing
    st = load_station(p["station_file"], jobs.station_overrides(p))
    path = path_vertices(read_table(input.path)) if read_meta(input.path).get("status") == "ok" else None
    traj, row = tune_step(st, p["segment"], path, p["c_e"], p["N"])
    write_table(trajectory_frame(traj) if traj is not None else pd.DataFrame(), output.trajectory,
                meta={"status": row["status"], "N": p["N"]})
    write_table(pd.DataFrame([row]), output.summary)


if "snakemake" in globals():
    main(snakemake.input, snakemake.output, snakemake.params, snakemake.log[0])  # noqa: F821
else:
    main(*jobs.standalone("tune_velocity"))
