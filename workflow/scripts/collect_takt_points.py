"""The rows of a station's time-constrained solves (config takt_refine, issue 30) as one table, in order."""

from ecomotion.jobs.log import start_log
from ecomotion.results.io import concat_tables, write_rows
from ecomotion.results.takt_columns import TAKT_POINT


def main(input, output, params, log):
    start_log(log)
    if input.stats:
        concat_tables(list(input.stats), output.table, order=("segment", "time_bound_s"))
    else:  # no gap wider than takt_refine.gap_s
        write_rows(TAKT_POINT, [], output.table)


if "snakemake" in globals():
    main(snakemake.input, snakemake.output, snakemake.params, snakemake.log[0])  # noqa: F821
