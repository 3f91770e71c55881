"""Station tables: segments, station totals and Pareto points (Parquet), the Table II text and an HTML page.

The electrical energy of every trajectory is computed here from the trajectory
files and the robot's motor data (params), so that the tuning and optimisation
jobs stay as they are and a change of the motor data reruns only this job.
"""

from ecomotion.dynamics.energy import Motors
from ecomotion.jobs.log import start_log
from ecomotion.report import tables
from ecomotion.report.cycle_time import format_cycle
from ecomotion.results.columns import MOVES, ORDERS, REPLAY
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
    notes = [tables.tradeoff_text(tables.tradeoff(pareto, energy=e)) for e in ("energy_nm2s", "electrical_energy_j")]
    extra = [(moves.assign(valid=moves["status"].eq("ok")), "Approach and depart moves at the welds", MOVES.meanings)]
    programs = tables.program_table([read_table(f) for f in input.programs])
    extra.append((programs, "Robot programs: each format's replay of the whole cycle per weight, and every refused "
                            "piece (program/ce<c_e>/replay.parquet has every piece)", REPLAY.meanings))
    text = (f"dynamics: {params.dynamics}\n" + tables.format_comparison(params.station, totals) + "\n\n"
            + format_cycle(totals))
    if input.sequence:  # sequence.order optimise: the given order against the optimised one
        orders = read_table(input.sequence[1])
        extra.append((orders, "Weld order: the file's and the optimised (velocity-tuned pair costs)", ORDERS.meanings))
        text += "\n\n" + format_orders(params.station, orders.to_dict("records"), read_order(input.sequence[0]))
    write_text(tables.station_html(params.station, params.description, totals, segments,
                                   [f"Dynamics: {params.dynamics}"] + notes, extra), output.html)
    write_text(text + "\n", output.comparison)
    print(text)


if "snakemake" in globals():
    main(snakemake.input, snakemake.output, snakemake.params, snakemake.log[0])  # noqa: F821
