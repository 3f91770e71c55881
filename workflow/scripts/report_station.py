"""Station tables: segments, station totals and Pareto points (Parquet), the Table II text and an HTML page.

The electrical energy of every trajectory is computed here from the trajectory
files and the robot's motor data (params), so that the tuning and optimisation
jobs stay as they are and a change of the motor data reruns only this job.
"""

from ecomotion import jobs
from ecomotion.energy import Motors
from ecomotion.io import read_table, read_trajectory, write_table, write_text
from ecomotion.report import tables


def main(input, output, params, log):
    jobs.start_log(log)
    motors = Motors(**params.motors) if params.motors else None
    trajs = {tuple(k): read_trajectory(f)[0] for k, f in zip(params.trajectory_keys, input.trajectories)}
    seg = tables.segments_table(read_table(input.plans), read_table(input.tuned), read_table(input.optimized),
                                params.names, tables.electrical_table(trajs, motors))
    moves = read_table(input.moves)
    st = tables.station_table(seg, moves)
    par = tables.pareto_table(st)
    write_table(seg, output.segments)
    write_table(st, output.station)
    write_table(par, output.pareto)
    notes = [tables.tradeoff_text(tables.tradeoff(par, energy=e)) for e in ("energy_nm2s", "electrical_energy_j")]
    write_text(tables.station_html(params.station, params.description, st, seg, notes, moves), output.html)
    text = tables.format_comparison(params.station, st)
    write_text(text + "\n", output.comparison)
    print(text)


if "snakemake" in globals():
    main(snakemake.input, snakemake.output, snakemake.params, snakemake.log[0])  # noqa: F821
