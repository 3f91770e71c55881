"""The review page's lines: every station against the line's takt, and the least electrical energy at it (issue 30).

Tables in, HTML strings out: :func:`line_tables` for the first screen, :func:`line_figures` below the cells.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..results.columns import LINE
from .html import Col, cycle_bar, esc, figure, finite, table
from .review_columns import bad_if_negative, cycle_parts, declared, meaning, signed, value


@dataclass
class LineReview:
    name: str
    table: pd.DataFrame  # results/lines/<line>/line.parquet
    takt_png: bytes | None = None
    energy_png: bytes | None = None  # energy at takt (issue 30)


def line_rows(ln: LineReview) -> list[dict]:
    df = ln.table[ln.table["method"] == "optimized"]
    scale = np.nanmax(np.r_[df["cycle_time_s"].to_numpy(float), df["takt_s"].to_numpy(float), 0.0])
    return [{**r, "bar": cycle_bar([("optimised", cycle_parts(r))], r["takt_s"], scale),
             "pos": int(r["position"]) + 1} for r in df.to_dict("records")]


LINE_COLS = [
    Col("Line", value("line")), declared(LINE, "Energy weight c_e", "c_e", "g"),
    Col("Position", value("pos"), tip="place in the flow"), Col("Station", value("station")),
    Col("Scenario", value("scenario")),
    Col("Cycle time [s]", value("cycle_time_s"), ".2f", "optimised: " + meaning(LINE, "cycle_time_s")),
    declared(LINE, "Takt [s]", "takt_s", ".2f"),
    declared(LINE, "Takt margin [s]", "takt_margin_s", signed(".2f"),
        bad_if_negative("takt_margin_s")),
    Col("Cycle (optimised)", value("bar"), raw=True, tip="travel, approach/depart, process, fixed; red: takt"),
    declared(LINE, "Bottleneck", "bottleneck",
        cls=lambda r: "bad" if r["bottleneck"] else ""),
    declared(LINE, "Electrical energy [kJ]", "electrical_energy_kj", ".2f"),
    declared(LINE, "Energy per year [MWh/year]", "energy_mwh_per_year", ".2f"),
]


def _delta(key):
    return lambda r: r[key] - r["electrical_energy_kj"] if finite(r.get(key)) and finite(r.get("electrical_energy_kj")) \
        else np.nan


LINE_TAKT_COLS = [  # the line table's at_takt rows (issue 30)
    Col("Line", value("line")), Col("Position", value("pos"), tip="place in the flow"), Col("Station", value("station")),
    declared(LINE, "Cycle at takt [s]", "cycle_time_s", ".2f"), declared(LINE, "Takt [s]", "takt_s", ".2f"),
    declared(LINE, "Slack [s]", "slack_s", signed(".2f"), bad_if_negative("slack_s")),
    declared(LINE, "Energy at takt [kJ]", "electrical_energy_kj", ".3f",
       cls=lambda r: "" if r["meets_takt"] else "bad"),
    declared(LINE, "Best single weight [kJ]", "single_weight_energy_kj", ".3f"),
    declared(LINE, "Velocity tuned [kJ]", "velocity_tuned_energy_kj", ".3f"),
    Col("Takt - 1 s [kJ]", _delta("takt_minus_1s_energy_kj"), signed(".3f"), "what 1 s less takt costs (empty: not met)"),
    Col("Takt + 1 s [kJ]", _delta("takt_plus_1s_energy_kj"), signed(".3f"), "what 1 s more takt saves"),
    declared(LINE, "Bottleneck", "bottleneck", cls=lambda r: "bad" if r["bottleneck"] else ""),
]


def line_takt_rows(ln: LineReview) -> list[dict]:
    df = ln.table[ln.table["method"] == "at_takt"]
    return [{**r, "pos": int(r["position"]) + 1} for r in df.to_dict("records")]


def line_tables(lines: list[LineReview]) -> list[str]:
    """The first screen's line tables: every station at the line's takt, then the energy at takt (if any)."""
    if not lines:
        return []
    body = ["<h2>Lines: every station against the line's takt (optimised)</h2>",
            table([r for ln in lines for r in line_rows(ln)], LINE_COLS, ident="lines")]
    takt_rows = [r for ln in lines for r in line_takt_rows(ln)]
    if takt_rows:
        body += ["<h2>Lines: least electrical energy at the line's takt (one front point per segment)</h2>",
                 table(takt_rows, LINE_TAKT_COLS, ident="lines_at_takt", bad=lambda r: not r["meets_takt"])]
    return body


def line_figures(lines: list[LineReview]) -> list[str]:
    """Per line its takt figure and, where made, its energy-at-takt figure."""
    body = []
    for ln in lines:
        body += [f"<h2>Line {esc(ln.name)}</h2>", figure(ln.takt_png, f"takt of line {ln.name}", 640)]
        if ln.energy_png:
            body.append(figure(ln.energy_png, f"energy at the takt of line {ln.name}", 640))
    return body
