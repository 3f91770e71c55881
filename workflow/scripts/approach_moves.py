"""Every weld's approach and depart moves of one station: straight TCP lines along the weld normal,
time-optimal at c_e = 0, verified (dense limits, clearance certificates with the tip exempt only in
the last stretch at the weld); one row per move and the trajectories. A failed move is a row with
its status and reason, the others are kept.
"""

import pandas as pd

from ecomotion import jobs
from ecomotion.approach import station_moves
from ecomotion.io import trajectory_frame, write_table
from ecomotion.report.tables import MOVE_COLUMNS
from ecomotion.station import load_station


def main(input, output, params, log):
    jobs.start_log(log)
    p = params.moves
    st = load_station(p["station_file"], {k: p[k] for k in ("N", "clearance_m", "approach_mm", "allow_zero_approach")})
    moves = station_moves(st)
    write_table(pd.DataFrame([m.row() for m in moves], columns=list(MOVE_COLUMNS)), output.table)
    frames = [trajectory_frame(m.trajectory).assign(weld=m.weld, move=m.move) for m in moves if m.trajectory is not None]
    write_table(pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(), output.trajectories,
                meta={"N": p["N"]})


if "snakemake" in globals():
    main(snakemake.input, snakemake.output, snakemake.params, snakemake.log[0])  # noqa: F821
