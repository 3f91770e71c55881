"""The run's review page, results/review.html: one self-contained HTML file over its stations, lines and cells."""

from pathlib import Path

import pandas as pd

from ecomotion.jobs.log import start_log
from ecomotion.report.review import CellReview, StationReview, review_page
from ecomotion.report.review_lines import LineReview
from ecomotion.results.io import read_table, write_text


def _png(f):
    return Path(f).read_bytes() if f and Path(f).is_file() else None


def _programs(files):
    frames = [read_table(f) for f in files]
    frames = [f for f in frames if len(f)]
    return pd.concat(frames, ignore_index=True) if frames else None


def main(input, output, params, log):
    start_log(log)
    programs = iter(input.programs)  # every station's weights in order
    stations = [StationReview(**p, totals=read_table(t), segments=read_table(s), moves=read_table(m),
                              pareto=read_table(pt), pareto_png=_png(png),
                              programs=_programs([next(programs) for _ in p["weights"]]))
                for p, t, s, m, pt, png in zip(params.stations, input.stations, input.segments, input.moves,
                                               input.pareto, input.pareto_png)]
    lines = [LineReview(name, read_table(t), _png(png), _png(e))
             for name, t, png, e in zip(params.lines, input.lines, input.takt_png, input.energy_png)]
    gantts = iter(input.gantt)
    cells = [CellReview(c["cell"], c["scenario"], read_table(t), {w: _png(next(gantts)) for w in c["weights"]})
             for c, t in zip(params.cells, input.cells)]
    write_text(review_page(stations, lines, cells, output.html, params.report, input.summary,
                           [tuple(c) for c in params.comparisons]), output.html)
    print(f"{output.html}: {len(stations)} stations, {len(lines)} lines, {len(cells)} cells")


if "snakemake" in globals():
    main(snakemake.input, snakemake.output, snakemake.params, snakemake.log[0])  # noqa: F821
