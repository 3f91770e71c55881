"""Optimise one segment for one energy weight (step iii), starting from its velocity-tuned motion.

Writes the optimised trajectory, the per-iteration log and a summary row. The
optimised motion is verified (limits, midpoint equations, continuous clearance
certificate) before it is written as valid; otherwise the verified
velocity-tuned trajectory is written as a fallback, with the reason.
"""

import pandas as pd

from ecomotion import jobs
from ecomotion.io import read_meta, read_table, trajectory_frame, trajectory_from_frame, write_table
from ecomotion.ocp import OcpSettings
from ecomotion.pipeline import ocp_step
from ecomotion.station import load_station


def main(input, output, params, log):
    jobs.start_log(log)
    p = params.ocp
    st = load_station(p["station_file"], jobs.station_overrides(p))
    ok = read_meta(input.trajectory).get("status") == "ok"
    start = trajectory_from_frame(read_table(input.trajectory), p["N"]) if ok else None
    traj, iters, row = ocp_step(st, p["segment"], start, p["c_e"], p["N"], p["cache_dir"],
                                OcpSettings(**p["settings"]))
    write_table(trajectory_frame(traj) if traj is not None else pd.DataFrame(), output.trajectory,
                meta={"status": row["status"], "N": p["N"]})
    write_table(pd.DataFrame(iters), output.iterations)
    write_table(pd.DataFrame([row]), output.summary)


if "snakemake" in globals():
    main(snakemake.input, snakemake.output, snakemake.params, snakemake.log[0])  # noqa: F821
else:
    main(*jobs.standalone("solve_ocp"))
