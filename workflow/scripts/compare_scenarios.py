"""Two scenarios of a station, or one station in two result trees, side by side: per segment, for the cycle,
and what changed in the inputs (comparison.parquet, inputs.parquet, comparison.html).

By hand, on two result trees (README "Comparing scenarios and runs"):

    python workflow/scripts/compare_scenarios.py A/results B/results --station stud_welding --scenario base
"""

import json
from pathlib import Path

from ecomotion.jobs.log import start_log
from ecomotion.report.compare import comparison_html, comparison_table, format_totals, input_changes
from ecomotion.results.io import read_table, write_table, write_text


def main(input, output, params, log):
    start_log(log)
    cmp = comparison_table(read_table(input.a_segments), read_table(input.b_segments), read_table(input.a_station),
                           read_table(input.b_station))
    changes = input_changes(json.loads(Path(input.a_record).read_text()), json.loads(Path(input.b_record).read_text()))
    write_table(cmp, output.table)
    write_table(changes, output.inputs)
    write_text(comparison_html(params.title, *params.labels, cmp, changes), output.html)
    print(format_totals(params.title, params.labels, cmp, changes))
    print(f"written: {output.table}, {output.inputs}, {output.html}")


if "snakemake" in globals():
    main(snakemake.input, snakemake.output, snakemake.params, snakemake.log[0])  # noqa: F821
else:
    from ecomotion.jobs.compare import two_trees

    main(*two_trees())
