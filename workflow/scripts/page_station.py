"""The station's page of every column (station.html): its segments and totals, the trade-off notes, the
approach and depart moves, the robot programs' replay of every weight and, where the weld order is
optimised, the two orders.

It reads the tables report_station wrote, so that those tables (and the takt allocation made from them)
need not wait for the robot programs that only this page shows.
"""

from ecomotion.jobs.log import start_log
from ecomotion.report import tables
from ecomotion.results.columns import MOVES, ORDERS, REPLAY
from ecomotion.results.io import read_table, write_text


def main(input, output, params, log):
    start_log(log)
    segments, totals, pareto = read_table(input.segments), read_table(input.station), read_table(input.pareto)
    moves = read_table(input.moves)
    notes = [tables.tradeoff_text(tables.tradeoff(pareto, energy=e)) for e in ("energy_nm2s", "electrical_energy_j")]
    extra = [(moves.assign(valid=moves["status"].eq("ok")), "Approach and depart moves at the welds", MOVES.meanings)]
    programs = tables.program_table([read_table(f) for f in input.programs])
    extra.append((programs, "Robot programs: each format's replay of the whole cycle per weight, and every refused "
                            "piece (program/ce<c_e>/replay.parquet has every piece)", REPLAY.meanings))
    if input.sequence:  # sequence.order optimise: the given order against the optimised one
        orders = read_table(input.sequence[1])
        extra.append((orders, "Weld order: the file's and the optimised (velocity-tuned pair costs)", ORDERS.meanings))
    write_text(tables.station_html(params.station, params.description, totals, segments,
                                   [f"Dynamics: {params.dynamics}"] + notes, extra), output.html)


if "snakemake" in globals():
    main(snakemake.input, snakemake.output, snakemake.params, snakemake.log[0])  # noqa: F821
