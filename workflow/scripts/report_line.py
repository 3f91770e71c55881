"""A line's table, its text, the takt figure and the energy at takt, from its stations' tables (issues 13, 30)."""

from pathlib import Path

from ecomotion.jobs.log import start_log
from ecomotion.report.figures import takt_energy_figure, takt_figure
from ecomotion.report.line import format_line, line_table
from ecomotion.results.io import read_table, write_table, write_text


def main(input, output, params, log):
    start_log(log)
    line = params.line
    stations = [(s, sc, read_table(f)) for (s, sc), f in zip(line["stations"], input.stations)]
    df = line_table(line, stations, [read_table(f) for f in input.fronts])
    write_table(df, output.table)
    text = format_line(line, df)
    write_text(text + "\n", output.text)
    takt_figure(df, f"line {line['name']}", Path(output.png).with_suffix(""))
    takt_energy_figure(df, f"line {line['name']}", Path(output.energy_png).with_suffix(""))
    print(text)


if "snakemake" in globals():
    main(snakemake.input, snakemake.output, snakemake.params, snakemake.log[0])  # noqa: F821
