"""Every optimised motion of one station at one weight tracked under model error: LQR and PD, perturbed arms.

Writes one row per segment, controller and perturbation (deviations, tracked clearance, verdict) and
the LQR's gain schedule of every segment (README "Tracking under model error"). The optimised motion
files are read, not changed.
"""

import numpy as np

from ecomotion.jobs.layout import CACHE_DIR
from ecomotion.jobs.log import start_log
from ecomotion.results.columns import GAINS, TRACKING
from ecomotion.results.io import read_trajectory, write_columns, write_rows
from ecomotion.station.build import load_cell
from ecomotion.steps.track import track_step
from ecomotion.tracking.evaluate import TrackingSettings
from ecomotion.tracking.plant import Payload


def main(input, output, params, log):
    start_log(log)
    p = params.track
    cell = load_cell(p["geometry"], p["clearance_m"], CACHE_DIR, p["drives"], p["objective"], p["torque_rate"])
    motions = []
    for segment, f in zip(p["segments"], input.optimized):
        traj, meta = read_trajectory(f)
        motions.append((segment, traj, str(meta.get("status", ""))))
    rows, gains = track_step(cell, Payload.of(p["payload"]), motions, p["c_e"], TrackingSettings.of(p["tracking"]))
    write_rows(TRACKING, rows, output.table)
    columns = {k: np.concatenate([g[k] for g in gains]) for k in gains[0]} if gains else {}
    write_columns(columns, output.gains, meta={"table": GAINS.name, "period_s": p["tracking"]["period_s"]})


if "snakemake" in globals():
    main(snakemake.input, snakemake.output, snakemake.params, snakemake.log[0])  # noqa: F821
