"""Station tables: segments, station totals and Pareto points (Parquet) and the Table II text.

The electrical energy of every trajectory is computed here from the trajectory
files and the robot's motor data (params), so that the tuning and optimisation
jobs stay as they are and a change of the motor data reruns only this job. The page of every column,
with the robot programs' replays, is page_station's (workflow/scripts/page_station.py), so that these
tables, and the takt allocation made from them, do not wait for the programs.
"""

from ecomotion.dynamics.energy import Motors
from ecomotion.jobs.log import start_log
from ecomotion.report import tables
from ecomotion.report.cycle_time import format_cycle
from ecomotion.results.io import read_table, read_trajectory, write_table, write_text
from ecomotion.sequencing.record import cycle_names, format_orders, read_order


def main(input, output, params, log):
    start_log(log)
    motors = Motors(**params.motors) if params.motors else None
    trajs = {tuple(k): read_trajectory(f)[0] for k, f in zip(params.trajectory_keys, input.trajectories)}
    segments = tables.segments_table(read_table(input.plans), read_table(input.tuned), read_table(input.optimized),
                                     cycle_names(input.sequence, params.names),
                                     tables.trajectory_table(trajs, motors), params.dynamics)
    moves = read_table(input.moves)
    totals = tables.station_table(segments, params.plant, params.objective, moves, params.process, params.dynamics)
    pareto = tables.pareto_table(totals)
    write_table(segments, output.segments)
    write_table(totals, output.station)
    write_table(pareto, output.pareto)
    text = (f"dynamics: {params.dynamics}\n" + tables.format_comparison(params.station, totals) + "\n\n"
            + format_cycle(totals))
    if input.sequence:  # sequence.order optimise: the given order against the optimised one
        orders = read_table(input.sequence[1])
        text += "\n\n" + format_orders(params.station, orders.to_dict("records"), read_order(input.sequence[0]))
    write_text(text + "\n", output.comparison)
    print(text)


if "snakemake" in globals():
    main(snakemake.input, snakemake.output, snakemake.params, snakemake.log[0])  # noqa: F821
