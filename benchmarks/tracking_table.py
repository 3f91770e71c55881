"""The tracking tables of a run as Markdown: per weight and segment, LQR and PD, nominal and worst arm.

    python benchmarks/tracking_table.py results/stud_welding/base [--tracking-dir tracking]

Reads every ``<dir>/ce*/tracking.parquet`` of the tracking jobs (docs/tracking.md)
and prints, per weight, one row per segment: the planned motion's dense clearance, and for LQR and
for PD on the nominal arm and on the segment's worst arm (the one with the smallest tracked
clearance) the largest joint deviation [mrad], the largest TCP deviation [mm] and the tracked
clearance [mm] (perturbed: the deviations the largest over the arms, the clearance the worst arm's);
the worst arm's clearance less d_c; then one summary line per weight and
controller (the worst over segments and arms). Numbers only, no judgement; the tables of docs/tracking.md
are this script's output.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "workflow"))

from ecomotion.report.tracking import simulated, worst_per_segment  # noqa: E402
from ecomotion.results.io import read_table  # noqa: E402


def rows_of(run: Path, sub: str) -> pd.DataFrame:
    files = sorted((run / sub).glob("ce*/tracking.parquet"))
    if not files:
        raise SystemExit(f"tracking_table: no {sub}/ce*/tracking.parquet under {run}")
    return pd.concat([read_table(f) for f in files], ignore_index=True)


def _mm(v: float) -> str:
    return f"{1e3 * v:.2f}"


def segment_table(rows: pd.DataFrame, ce: float) -> list[str]:
    sim = simulated(rows[rows["c_e"] == ce])
    worst = worst_per_segment(sim)
    head = ("| seg | T [s] | planned clr [mm] | LQR nominal: joint [mrad] / TCP [mm] / clr [mm] | LQR worst arm | "
            "LQR perturbed: joint / TCP (largest) / clr (worst arm) | clr - d_c | PD nominal | PD worst arm | "
            "PD perturbed | clr - d_c |")
    out = [head, "|" + "---|" * (head.count("|") - 1)]
    for seg, g in sim.groupby("segment", sort=True):
        cells = [f"{seg:02d}", f"{g['travel_time_s'].iloc[0]:.3f}", _mm(g["planned_clearance_m"].iloc[0])]
        for ctrl in ("lqr", "pd"):
            c = g[g["controller"] == ctrl]
            nom = c[c["perturbation"] == "nominal"].iloc[0]
            w = worst[(worst["segment"] == seg) & (worst["controller"] == ctrl)].iloc[0]
            clr = "diverged" if w["status"] == "diverged" else _mm(w["min_clearance_m"])
            cells += [f"{1e3 * nom['max_joint_deviation_rad']:.2g} / {_mm(nom['max_tcp_deviation_m'])} / "
                      f"{_mm(nom['min_clearance_m'])}", str(w["perturbation"]),
                      f"{1e3 * c['max_joint_deviation_rad'].max():.2f} / {_mm(c['max_tcp_deviation_m'].max())} / {clr}",
                      _mm(w["min_clearance_m"] - w["clearance_required_m"])]
        out.append("| " + " | ".join(cells) + " |")
    return out


def summary(rows: pd.DataFrame) -> list[str]:
    sim = simulated(rows)
    out = ["| c_e | controller | segments | arms | largest joint dev. [mrad] | largest TCP dev. [mm] | "
           "smallest planned clr [mm] | worst tracked clr [mm] (seg, arm) | largest clr loss [mm] | "
           "worst clr - d_c [mm] | saturated periods | diverged |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for (ce, ctrl), g in sim.groupby(["c_e", "controller"], sort=True):
        k = g["min_clearance_m"].idxmin()
        dc = float(g["clearance_required_m"].iloc[0])
        out.append(f"| {ce:g} | {ctrl} | {g['segment'].nunique()} | {g['perturbation'].nunique()} | "
                   f"{1e3 * g['max_joint_deviation_rad'].max():.2f} | {_mm(g['max_tcp_deviation_m'].max())} | "
                   f"{_mm(g['planned_clearance_m'].min())} | {_mm(g.loc[k, 'min_clearance_m'])} "
                   f"(seg{int(g.loc[k, 'segment']):02d}, {g.loc[k, 'perturbation']}) | "
                   f"{_mm(g['clearance_loss_m'].max())} | {_mm(g.loc[k, 'min_clearance_m'] - dc)} | "
                   f"{int(g['saturated_periods'].sum())} | {int(g['status'].eq('diverged').sum())} |")
    return out


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("run", type=Path, help="results/<station>/<scenario>")
    ap.add_argument("--tracking-dir", default="tracking", help="the tracking jobs' folder under it")
    a = ap.parse_args(argv)
    rows = rows_of(a.run, a.tracking_dir)
    missing = rows[rows["status"] == "no_motion"]
    print("\n".join(summary(rows)))
    if len(missing):
        print(f"\n(no motion, not tracked: {', '.join(f'seg{s:02d} c_e {c:g}' for s, c in zip(missing.segment, missing.c_e))})")
    for ce in sorted(rows["c_e"].unique()):
        print(f"\nc_e = {ce:g}\n")
        print("\n".join(segment_table(rows, ce)))
    assert np.isfinite(simulated(rows)["max_tcp_deviation_m"]).all()


if __name__ == "__main__":
    main()
