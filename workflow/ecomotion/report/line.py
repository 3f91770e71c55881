"""The line table of a line review: every station's cycle time against the line's takt (issue 13).

:func:`line_table` joins the stations' own tables (``report/station.parquet``) in flow order: per
station, weight and method the cycle time and its parts, the margin to the line's takt, which station
is the bottleneck, and the energy per cycle and per year at the line's cycles per year. With the
stations' takt fronts (``report/takt_fronts.parquet``, issue 30) one ``at_takt`` row per station more: the
least energy that meets the line's takt (:func:`ecomotion.report.takt.line_columns`), its slack, what the
takt 1 s shorter or longer would cost or save, and the bottleneck: the station with the least slack.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..results.columns import LINE
from .cycle_time import PARTS
from .takt import line_columns

AT_TAKT = "at_takt"


def line_table(line: dict, stations: list[tuple[str, str, pd.DataFrame]],
               fronts: list[pd.DataFrame] | None = None) -> pd.DataFrame:
    """``line``: name, takt_s, cycles_per_year; ``stations``: (station, scenario, its station table) in
    flow order. One row per station, weight and method (:data:`~ecomotion.results.columns.LINE`), and
    with ``fronts`` (each station's takt fronts, in the same order) its at_takt row."""
    takt, cycles = float(line["takt_s"]), float(line["cycles_per_year"])
    rows = []
    for pos, (name, scenario, st) in enumerate(stations):
        for _, r in st.iterrows():
            e = float(r["electrical_energy_j"])
            rows.append({"line": line["name"], "position": pos, "station": name, "scenario": scenario,
                         "c_e": float(r["c_e"]), "objective": r["objective"], "method": r["method"],
                         "complete": bool(r["complete"]),
                         **{c: float(r[c]) for c in PARTS.values()},
                         "cycle_time_s": float(r["cycle_time_s"]), "takt_s": takt,
                         "takt_margin_s": takt - float(r["cycle_time_s"]),
                         "meets_takt": bool(float(r["cycle_time_s"]) <= takt),
                         "bottleneck": False, "electrical_energy_kj": e / 1e3,
                         "energy_mwh_per_year": e / 3.6e9 * cycles, "dynamics": str(r.get("dynamics", ""))})
    for pos, ((name, scenario, st), fr) in enumerate(zip(stations, fronts or [])):
        c = line_columns(fr, st, takt)
        e = c["electrical_energy_kj"]
        rows.append({"line": line["name"], "position": pos, "station": name, "scenario": scenario, "c_e": np.nan,
                     "objective": st["objective"].iloc[0], "method": AT_TAKT, "complete": c["complete"],
                     **{k: c[k] for k in (*PARTS.values(), "cycle_time_s", "electrical_energy_kj", "slack_s",
                                          "takt_minus_1s_energy_kj", "takt_plus_1s_energy_kj",
                                          "single_weight_energy_kj", "velocity_tuned_energy_kj")},
                     "takt_s": takt, "takt_margin_s": takt - c["cycle_time_s"],
                     "meets_takt": c["status"] in ("optimal", "best_found"), "bottleneck": False,
                     "energy_mwh_per_year": e / 3.6e6 * cycles, "dynamics": str(st["dynamics"].iloc[0])})
    df = pd.DataFrame(rows, columns=LINE.names)
    at = df[df["method"] == AT_TAKT]
    if len(at) and np.isfinite(at["slack_s"].to_numpy(float)).any():
        df.loc[at.index[int(np.nanargmin(at["slack_s"].to_numpy(float)))], "bottleneck"] = True
    for _, g in df.groupby(["c_e", "method"]):
        t = g["cycle_time_s"].to_numpy(float)
        if np.isfinite(t).any():
            df.loc[g.index[int(np.nanargmax(t))], "bottleneck"] = True
    return df.sort_values(["c_e", "method", "position"], kind="stable", na_position="last").reset_index(drop=True)


def format_line(line: dict, df: pd.DataFrame) -> str:
    """The line table as text: per weight and method the stations' cycle times, margins and the bottleneck."""
    out = [f"line {line['name']}: takt {float(line['takt_s']):.2f} s, {float(line['cycles_per_year']):.0f} cycles a year"]
    for (ce, method), g in df.groupby(["c_e", "method"], sort=True):
        out.append(f"  weight {ce:g}, {method}:")
        for _, r in g.iterrows():
            flag = "  bottleneck" if r["bottleneck"] else ""
            miss = "  MISSES THE TAKT" if not r["meets_takt"] else ""
            out.append(f"    {r['position'] + 1}. {r['station']:<20} cycle {r['cycle_time_s']:7.2f} s "
                       f"(travel {r['cycle_travel_time_s']:.2f}, approach/depart {r['approach_depart_time_s']:.2f}, "
                       f"process {r['process_time_s']:.2f}, fixed {r['fixed_time_s']:.2f})  margin "
                       f"{r['takt_margin_s']:+7.2f} s  {r['electrical_energy_kj']:.2f} kJ, "
                       f"{r['energy_mwh_per_year']:.2f} MWh/year{flag}{miss}"
                       + ("" if r["complete"] else "  incomplete"))
    at = df[df["method"] == AT_TAKT]
    if len(at):
        out.append("  at the takt, least electrical energy (one front point per segment, issue 30):")
    for _, r in at.iterrows():
        if not r["complete"]:
            out.append(f"    {r['position'] + 1}. {r['station']:<20} incomplete (a segment or move without a motion)")
            continue
        if not r["meets_takt"]:
            out.append(f"    {r['position'] + 1}. {r['station']:<20} CANNOT MEET THE TAKT: fastest cycle "
                       f"{r['cycle_time_s']:.2f} s (slack {r['slack_s']:+.2f} s)" + ("  bottleneck" if r["bottleneck"] else ""))
            continue
        d = [f"{lab} {v - r['electrical_energy_kj']:+.3f} kJ" if np.isfinite(v) else f"{lab} not met"
             for lab, v in (("takt -1 s", r["takt_minus_1s_energy_kj"]), ("takt +1 s", r["takt_plus_1s_energy_kj"]))]
        ref = [f"{lab} {v:.3f} kJ" if np.isfinite(v) else f"{lab} misses"
               for lab, v in (("best single weight", r["single_weight_energy_kj"]),
                              ("velocity tuned", r["velocity_tuned_energy_kj"]))]
        out.append(f"    {r['position'] + 1}. {r['station']:<20} cycle {r['cycle_time_s']:7.2f} s, slack "
                   f"{r['slack_s']:+.2f} s, {r['electrical_energy_kj']:.3f} kJ ({', '.join(ref)}); "
                   f"{', '.join(d)}" + ("  bottleneck" if r["bottleneck"] else ""))
    shortest = (at["takt_s"] - at["slack_s"]).to_numpy(float)
    if len(at) and at["complete"].all() and np.isfinite(shortest).all():
        out.append(f"  the shortest takt the line can run at: {shortest.max():.2f} s "
                   f"(the bottleneck's fastest cycle; the line's takt {float(line['takt_s']):.2f} s)")
    return "\n".join(out)
