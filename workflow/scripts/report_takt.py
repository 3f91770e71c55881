"""A station's energy at takt: every segment's time-energy front and the least-energy allocation (issue 30).

The fronts hold the sweep's motions and, with config takt_refine, the time-constrained ones where the
sweep was too coarse (collect_takt_points' table of the solve_takt_point jobs).
"""

from ecomotion.jobs.log import start_log
from ecomotion.report.takt import format_takt, fronts_table, takt_table
from ecomotion.results.io import read_table, write_table, write_text


def main(input, output, params, log):
    start_log(log)
    points = read_table(input.points[0]) if input.points else None
    fronts, table = takt_table(fronts_table(read_table(input.segments), points), read_table(input.station),
                               params.takt["takt_s"], params.takt["source"])
    write_table(fronts, output.fronts)
    write_table(table, output.table)
    text = format_takt(params.station, table)
    write_text(text + "\n", output.text)
    print(text)


if "snakemake" in globals():
    main(snakemake.input, snakemake.output, snakemake.params, snakemake.log[0])  # noqa: F821
