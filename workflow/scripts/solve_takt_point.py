"""Solve one segment within a travel time (issue 30): its least electrical energy in a gap of its front.

Starts from the gap's faster neighbour (its trajectory is the input) and writes the time-bounded motion,
the per-iteration log and its row (ecomotion.steps.time_bound). A motion that fails the verdict or does
not improve on its start is not written: the row says fallback or failed, with the reason.
"""

from ecomotion.jobs.layout import CACHE_DIR
from ecomotion.jobs.log import start_log
from ecomotion.ocp import OcpSettings
from ecomotion.results.io import read_trajectory, write_records, write_rows, write_trajectory
from ecomotion.results.statuses import OPTIMIZED_VALID, TUNED_VALID
from ecomotion.results.takt_columns import TAKT_POINT
from ecomotion.station.build import load_cell
from ecomotion.steps.time_bound import time_bound_step

VALID = {"optimized": OPTIMIZED_VALID, "velocity_tuned": TUNED_VALID}


def main(input, output, params, log):
    start_log(log)
    p = params.point
    station = load_cell(p["geometry"], p["clearance_m"], CACHE_DIR, p["drives"], p["objective"], p["torque_rate"])
    start, meta = read_trajectory(input.start)
    ok = meta.get("status") in VALID[p["point"]["start_method"]]
    trajectory, iterations, row = time_bound_step(station, p["segment"], start if ok else None, p["point"], p["N"],
                                                  p["cache_dir"], OcpSettings(**p["settings"]))
    write_trajectory(trajectory, output.trajectory, row["status"], p["N"])
    write_records(iterations, output.iterations)
    write_rows(TAKT_POINT, [row], output.summary)
    print(f"seg{p['segment']:02d} within {p['point']['label']} s: {row['status']} {row.get('reason', '')}")


if "snakemake" in globals():
    main(snakemake.input, snakemake.output, snakemake.params, snakemake.log[0])  # noqa: F821
