"""A comparison run by hand on two result trees: one station's files in each, as the rule gets them.

``python workflow/scripts/compare_scenarios.py A/results B/results --station S --scenario SC`` compares
station S of scenario SC in tree A with the same (or ``--scenario-b``) in tree B: the station and
segment tables and the prepared records that each tree's run wrote, found by the layout's templates
(:data:`~ecomotion.jobs.layout.PATHS`) below each results folder. A missing file ends it with one line.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from types import SimpleNamespace

from .layout import PATHS

FILES = {"segments": ("report_station", "segments"), "station": ("report_station", "station"),
         "record": ("prepare_station", "station")}


def tree_file(results: Path, rule: str, key: str, station: str, scenario: str) -> Path:
    """A result file of a station in the results folder ``results`` (a tree's ``results/``)."""
    rel = PATHS[rule][key].format(station=station, scenario=scenario).removeprefix("results/")
    return Path(results) / rel


def two_trees(argv: list[str] | None = None) -> tuple:
    """(input, output, params, log) of the comparison of one station in two result trees."""
    ap = argparse.ArgumentParser(description="Compare one station in two result trees (A, then B).")
    ap.add_argument("a", type=Path, help="results folder of run A (e.g. A/results)")
    ap.add_argument("b", type=Path, help="results folder of run B")
    ap.add_argument("--station", required=True)
    ap.add_argument("--scenario", default="base", help="the scenario in A (and in B, unless --scenario-b)")
    ap.add_argument("--scenario-b", default=None, help="the scenario in B")
    ap.add_argument("--out", type=Path, default=Path("comparison"),
                    help="folder for comparison.parquet, inputs.parquet and comparison.html (default: comparison)")
    a = ap.parse_args(argv)
    sb = a.scenario_b or a.scenario
    files = {}
    for side, root, scenario in (("a", a.a, a.scenario), ("b", a.b, sb)):
        for name, (rule, key) in FILES.items():
            f = tree_file(root, rule, key, a.station, scenario)
            if not f.is_file():
                ap.error(f"{f}: no such file (has {root} run {a.station} in scenario {scenario}?)")
            files[f"{side}_{name}"] = str(f)
    la, lb = f"{a.a} ({a.scenario})", f"{a.b} ({sb})"
    out = {"table": "comparison.parquet", "inputs": "inputs.parquet", "html": "comparison.html"}
    return (SimpleNamespace(**files), SimpleNamespace(**{k: str(a.out / v) for k, v in out.items()}),
            SimpleNamespace(title=f"{a.station}: result tree A against B", labels=[la, lb]), None)
