"""The parts of the self-contained review pages: tables with human headers, inline SVG bars, embedded PNGs.

Pure string building: every page is one HTML file with its style and its one small script (sorting
a table by a column) inline, images as ``data:`` URIs, and links only to local result files, so it
opens from the disk without a server and loads nothing from the network.
"""

from __future__ import annotations

import base64
import html
import math
import posixpath
from dataclasses import dataclass
from typing import Callable

import numpy as np

CSS = """
body{font-family:"DejaVu Sans",Arial,sans-serif;font-size:13px;margin:10px 10px;color:#222}
h1{font-size:20px;margin:0 0 4px 0}
h2{font-size:16px;margin:22px 0 4px 0;border-bottom:1px solid #bbb;padding-bottom:2px}
h3{font-size:14px;margin:12px 0 4px 0}
p{margin:3px 0}
.meta{color:#444}
table{border-collapse:collapse;margin:4px 0 10px 0}
th,td{border:1px solid #ccc;padding:2px 4px;text-align:right;white-space:nowrap}
th{background:#eef1f4;font-weight:600;text-align:center;white-space:normal;vertical-align:bottom}
table.sortable th{cursor:pointer}
td.t{text-align:left}
td.w{text-align:left;white-space:normal;max-width:32em}
tr.bad td{color:#b00}
td.bad{color:#b00;font-weight:600}
td.good{color:#070}
caption{text-align:left;font-weight:600;padding:2px 0}
details{margin:4px 0 8px 0}
summary{cursor:pointer;font-weight:600}
.legend span{display:inline-block;width:10px;height:10px;margin:0 3px 0 10px;vertical-align:middle}
.links a{margin-right:10px}
.row{display:flex;flex-wrap:wrap;gap:16px;align-items:flex-start}
img.fig{max-width:100%;height:auto;border:1px solid #ddd}
svg{vertical-align:middle}
"""

# One click on a header sorts its table by that column (numbers by their data-v, text otherwise);
# a second click reverses. Nothing else runs on the page.
SORT_JS = """
document.querySelectorAll("table.sortable").forEach(function (table) {
  table.querySelectorAll("th").forEach(function (th, col) {
    th.addEventListener("click", function () {
      var rows = Array.prototype.slice.call(table.querySelectorAll("tr")).slice(1);
      var up = th.getAttribute("data-up") !== "1";
      th.setAttribute("data-up", up ? "1" : "0");
      rows.sort(function (a, b) {
        var x = a.children[col], y = b.children[col];
        var u = parseFloat(x.getAttribute("data-v")), v = parseFloat(y.getAttribute("data-v"));
        var d = (isNaN(u) || isNaN(v)) ? x.textContent.localeCompare(y.textContent) : u - v;
        return up ? d : -d;
      });
      rows.forEach(function (r) { table.appendChild(r); });
    });
  });
});
"""

#: the four parts of a cycle, their colours in the bars and their legend
PART_COLOURS = {"travel": ("#3b6ea8", "travel between the welds"),
                "approach_depart": ("#7fb8e0", "approach/depart"),
                "process": ("#d9b44a", "process (welding)"),
                "fixed": ("#a8a8a8", "fixed (part transfer)")}
TAKT_COLOUR = "#c0392b"


def esc(v) -> str:
    return html.escape(str(v))


def finite(v) -> bool:
    try:
        return math.isfinite(float(v))
    except (TypeError, ValueError):
        return False


def num(v, fmt: str = ".2f") -> str:
    """A number as the tables show it ('' for a missing one)."""
    return format(float(v), fmt) if finite(v) else ""


def flag(v) -> str:
    return "yes" if bool(v) else "no"


@dataclass(frozen=True)
class Col:
    """A column of a page table: its header (with unit), how a row gives its cell, its tooltip."""

    header: str
    value: Callable[[dict], object]  # the cell's value (a number sorts by it)
    fmt: str | Callable | None = None  # format spec of a number, or a function value -> HTML text
    tip: str = ""
    cls: Callable[[dict], str] | None = None  # an extra class of the cell (bad, good)
    raw: bool = False  # the formatted value is HTML already (links, SVG)


def cell(col: Col, row: dict) -> str:
    v = col.value(row)
    if callable(col.fmt):
        text = col.fmt(v)
    elif col.fmt is not None:
        text = num(v, col.fmt)
    else:
        text = flag(v) if isinstance(v, bool) else ("" if v is None else str(v))
    text = text if col.raw else esc(text)
    if text == "" and isinstance(v, (float, np.floating)):  # a missing number
        text = "&ndash;"
    classes = []
    if isinstance(v, str) and not col.fmt:
        classes.append("t")
    if col.cls is not None and col.cls(row):
        classes.append(col.cls(row))
    attrs = (f' class="{" ".join(classes)}"' if classes else "") + (f' data-v="{float(v):.9g}"'
                                                                     if finite(v) and not isinstance(v, bool) else "")
    return f"<td{attrs}>{text}</td>"


def table(rows: list[dict], cols: list[Col], caption: str = "", ident: str = "", sortable: bool = False,
          bad: Callable[[dict], bool] | None = None) -> str:
    """A table of ``rows`` (dicts) in the columns ``cols``; rows for which ``bad`` holds are red."""
    attrs = (f' id="{esc(ident)}"' if ident else "") + (' class="sortable"' if sortable else "")
    head = "".join(f'<th title="{esc(c.tip)}">{esc(c.header)}</th>' for c in cols)
    body = []
    for r in rows:
        cls = ' class="bad"' if bad is not None and bad(r) else ""
        body.append(f"<tr{cls}>" + "".join(cell(c, r) for c in cols) + "</tr>")
    cap = f"<caption>{esc(caption)}</caption>" if caption else ""
    return f"<table{attrs}>{cap}<tr>{head}</tr>{''.join(body)}</table>"


def link(href: str, text: str, tip: str = "") -> str:
    title = f' title="{esc(tip)}"' if tip else ""
    return f'<a href="{esc(href)}"{title}>{esc(text)}</a>'


def relative(path: str, page: str) -> str:
    """A result file's path (relative to the project) as a link from the page at ``page``."""
    return posixpath.relpath(path, posixpath.dirname(page) or ".")


def data_uri(png: bytes | None) -> str:
    return "data:image/png;base64," + base64.b64encode(png).decode("ascii") if png else ""


def figure(png: bytes | None, alt: str, width: int = 560) -> str:
    """An embedded PNG (a data URI: nothing to load), or a note that the figure is missing."""
    if not png:
        return f"<p class='meta'>({esc(alt)}: no figure)</p>"
    return f'<img class="fig" width="{width}" alt="{esc(alt)}" src="{data_uri(png)}">'


def cycle_bar(bars: list[tuple[str, dict]], takt: float, scale: float, width: int = 230) -> str:
    """A small stacked bar chart as inline SVG: per bar (label, {part: seconds}) the cycle's four parts
    (:data:`PART_COLOURS`) side by side, all to one ``scale`` [s across the width], and the takt as a red line."""
    h, gap = 9, 3
    height = len(bars) * (h + gap) + gap
    px = (width - 2) / scale if scale > 0 else 0.0
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{height}" role="img">']
    for i, (label, parts) in enumerate(bars):
        x, y = 1.0, gap + i * (h + gap)
        total = sum(v for v in parts.values() if finite(v))
        for part, (colour, name) in PART_COLOURS.items():
            v = parts.get(part, 0.0)
            if not finite(v) or v <= 0:
                continue
            w = v * px
            out.append(f'<rect x="{x:.1f}" y="{y}" width="{w:.1f}" height="{h}" fill="{colour}">'
                       f"<title>{esc(label)}: {esc(name)} {v:.2f} s of {total:.2f} s</title></rect>")
            x += w
    if finite(takt) and takt > 0:
        xt = 1 + takt * px
        out.append(f'<line x1="{xt:.1f}" y1="0" x2="{xt:.1f}" y2="{height}" stroke="{TAKT_COLOUR}" '
                   f'stroke-width="2"><title>takt {takt:.2f} s</title></line>')
    out.append("</svg>")
    return "".join(out)


def legend(takt: bool = True) -> str:
    items = "".join(f'<span style="background:{c}"></span>{esc(n)}' for c, n in PART_COLOURS.values())
    if takt:
        items += f'<span style="background:{TAKT_COLOUR};width:3px"></span>takt'
    return f'<p class="legend meta">{items}</p>'


def page(title: str, body: list[str], script: bool = True) -> str:
    """One self-contained page: inline style, inline script, no external resource."""
    js = f"<script>{SORT_JS}</script>" if script else ""
    return ("<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>"
            f"<meta name='viewport' content='width=device-width'><link rel='icon' href='data:,'><title>{esc(title)}</title>"
            f"<style>{CSS}</style></head><body>" + "\n".join(body) + js + "</body></html>\n")
