"""The station's tracked clearance against d_c over its weights, LQR against PD: table, HTML page and figure."""

from pathlib import Path

import pandas as pd

from ecomotion.jobs.log import start_log
from ecomotion.report.figures import tracking_figure
from ecomotion.report.tracking import station_tracking, tracking_html, tracking_text
from ecomotion.results.io import read_table, write_table, write_text


def main(input, output, params, log):
    start_log(log)
    rows = pd.concat([read_table(f) for f in input.tables], ignore_index=True)
    station = station_tracking(rows)
    write_table(station, output.table)
    write_text(tracking_html(params.title, station, rows), output.html)
    tracking_figure(rows, params.title, Path(output.png).with_suffix(""))
    print("\n".join(tracking_text(station)))


if "snakemake" in globals():
    main(snakemake.input, snakemake.output, snakemake.params, snakemake.log[0])  # noqa: F821
