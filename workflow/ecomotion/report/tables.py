"""Station tables from the per-segment summaries and trajectories (pure pandas and numpy).

segments (one row per segment, weight and method), station (one row per
weight and method), pareto (the points of the c_e sweep and the front), the
cross-station summary, the Table II comparison as text, and the same tables
rendered as HTML for the Snakemake report. Every column, its type and meaning is in
:mod:`ecomotion.results.columns` (and docs/reports.md); names carry their units.
"""

from __future__ import annotations

import html

import numpy as np
import pandas as pd

from ..dynamics.energy import Motors, electrical_energy
from ..results.columns import PARETO, SEGMENTS, STATION, SUMMARY
from ..results.statuses import OPTIMIZED_VALID, TUNED_VALID
from ..dynamics import wrist
from .cycle_time import cycle_columns

METHODS = ("velocity_tuned", "optimized")
VALID = {"velocity_tuned": TUNED_VALID, "optimized": OPTIMIZED_VALID}

#: default of settings.plant (the station schema's), for tables built without a station
PLANT_DEFAULTS = {"cycles_per_year": 200000, "price_per_kwh": 0.15, "currency": "EUR", "co2_kg_per_kwh": 0.25}
def _change(new, base) -> float:
    return float(100.0 * (new / base - 1.0)) if base and np.isfinite(base) and base > 0 else np.nan


# -- segments ------------------------------------------------------------------------------
def trajectory_table(trajectories: dict, motors: Motors | None) -> pd.DataFrame:
    """:func:`electrical_table` and the wrist's travel and reversals (:func:`ecomotion.dynamics.wrist.segment_columns`)
    per (method, segment, c_e) -> trajectory."""
    el = electrical_table(trajectories, motors)
    rows = [{"segment": int(segment), "c_e": float(ce), "method": method, **wrist.segment_columns(traj)}
            for (method, segment, ce), traj in trajectories.items()]
    wr = pd.DataFrame(rows, columns=["segment", "c_e", "method", *wrist.segment_columns(None)])
    return el.merge(wr, on=["segment", "c_e", "method"], how="left") if len(el) else el


def electrical_table(trajectories: dict, motors: Motors | None) -> pd.DataFrame:
    """Electrical energy per (method, segment, c_e) -> trajectory (None for a failed one)."""
    rows = []
    for (method, segment, ce), traj in trajectories.items():
        r = {"segment": int(segment), "c_e": float(ce), "method": method,
             "electrical_energy_j": np.nan, "copper_loss_j": np.nan}
        if traj is not None and motors is not None:
            e = electrical_energy(motors, traj)
            r |= {"electrical_energy_j": e.electrical_energy_j, "copper_loss_j": e.copper_loss_j}
        rows.append(r)
    return pd.DataFrame(rows, columns=["segment", "c_e", "method", "electrical_energy_j", "copper_loss_j"])


def segments_table(plans: pd.DataFrame, tuned: pd.DataFrame, optimized: pd.DataFrame,
                   names: list[tuple[str, str]], electrical: pd.DataFrame | None = None,
                   dynamics: str = "") -> pd.DataFrame:
    """One row per segment, energy weight and method, with the columns of :data:`~ecomotion.results.columns.SEGMENTS`;
    ``dynamics``: which dynamics produced the motions (:attr:`ecomotion.robot.robot.Robot.dynamics`)."""
    df = pd.concat([tuned, optimized], ignore_index=True)
    df["start"] = [names[int(s)][0] for s in df["segment"]]
    df["end"] = [names[int(s)][1] for s in df["segment"]]
    p = plans.set_index("segment")
    df["path_vertices"] = [int(p.loc[s, "vertices"]) for s in df["segment"]]
    df["valid"] = [status in VALID[m] for status, m in zip(df["status"], df["method"])]
    df["fallback"] = (df["method"] == "optimized") & (df["status"] == "fallback")
    df["reason"] = df["reason"].fillna("") if "reason" in df else ""
    if electrical is not None and len(electrical):
        df = df.merge(electrical, on=["segment", "c_e", "method"], how="left")
    df["dynamics"] = dynamics
    for c in SEGMENTS.names:
        if c not in df:
            df[c] = np.nan
    return df[SEGMENTS.names].sort_values(["c_e", "method", "segment"], kind="stable").reset_index(drop=True)


# -- station -------------------------------------------------------------------------------
def _has(s: pd.DataFrame) -> pd.Series:
    return ~(s["status"].eq("failed") | s["travel_time_s"].isna())


def station_table(seg: pd.DataFrame, plant: dict | None = None, objective: str = "paper",
                  moves: pd.DataFrame | None = None, process: dict | None = None,
                  dynamics: str = "") -> pd.DataFrame:
    """One row per energy weight and method: cycle sums and the optimised change against velocity tuned;
    what the plant pays at ``plant`` (settings.plant: cycles per year, price, emission factor); the cycle
    time with the process and fixed times of ``process`` (settings.process as prepared) against its takt.

    The changes are taken over the segments that both methods have (all of them unless one failed).
    ``moves``: the approach/depart table (:data:`~ecomotion.results.columns.MOVES`); without it the
    approach/depart columns are empty (unknown), with an empty one (no approach moves) they are 0.
    ``dynamics``: which dynamics produced the motions (:attr:`ecomotion.robot.robot.Robot.dynamics`).
    """
    plant = PLANT_DEFAULTS | (plant or {})
    rows = []
    sums = ("cycle_travel_time_s", "energy_nm2s", "electrical_energy_j", "copper_loss_j")
    cols = ("travel_time_s", "energy_nm2s", "electrical_energy_j", "copper_loss_j")
    if moves is None:
        move_time, move_failed = np.nan, 0
    else:
        good = moves["status"].eq("ok") if len(moves) else pd.Series(dtype=bool)
        move_failed = int((~good).sum())
        move_time = float(moves.loc[good, "travel_time_s"].sum())  # of the verified ones, like the segments
    for ce, g in seg.groupby("c_e", sort=True):
        per = {m: g[g["method"] == m].set_index("segment") for m in METHODS}
        both = _has(per["velocity_tuned"]) & _has(per["optimized"]).reindex(per["velocity_tuned"].index,
                                                                              fill_value=False)
        for m in METHODS:
            s = per[m]
            failed = int((~_has(s)).sum())
            r = {"c_e": ce, "method": m, "segments": len(s), "complete": failed == 0 and move_failed == 0,
                 "failed": failed, "fallbacks": int(s["fallback"].sum())}
            r |= {k: float(s[c].sum(min_count=1)) for k, c in zip(sums, cols)}
            r |= {"approach_depart_time_s": move_time, "approach_depart_failed": move_failed}
            r |= cycle_columns(r["cycle_travel_time_s"], move_time, process)
            r |= {"travel_time_change_pct": np.nan, "energy_change_pct": np.nan, "electrical_energy_change_pct": np.nan}
            r |= {"objective": objective, "dynamics": dynamics} | plant_costs(r["electrical_energy_j"], plant)
            r |= {k: float(s[k].sum(min_count=1)) if k in s else np.nan for k in wrist.segment_columns(None)}
            r |= {"wrist_travel_change_pct": np.nan, "wrist_reversal_ratio": np.nan, "wrist_criteria": ""}
            if m == "optimized":
                common = both[both].index
                a, b = per["optimized"].loc[common], per["velocity_tuned"].loc[common]
                for key, c in (("travel_time_change_pct", "travel_time_s"), ("energy_change_pct", "energy_nm2s"),
                               ("electrical_energy_change_pct", "electrical_energy_j")):
                    r[key] = _change(a[c].sum(min_count=1), b[c].sum(min_count=1))
                r |= wrist.station_columns(a, b)
            rows.append(r)
    return pd.DataFrame(rows, columns=STATION.names)


def plant_costs(energy_j: float, plant: dict) -> dict:
    """Per cycle [kJ], per year [MWh/year], its cost [currency/year] and CO2 [t/year] of one cycle's energy."""
    kwh_year = energy_j / 3.6e6 * plant["cycles_per_year"]
    return {"electrical_energy_kj": energy_j / 1e3, "energy_mwh_per_year": kwh_year / 1e3,
            "energy_cost_per_year": kwh_year * plant["price_per_kwh"], "currency": plant["currency"],
            "co2_t_per_year": kwh_year * plant["co2_kg_per_kwh"] / 1e3}


def _pct(v: float, fmt: str) -> str:
    return format(v, fmt) + "%" if np.isfinite(v) else "-"


def format_comparison(station: str, totals: pd.DataFrame) -> str:
    """The paper's Table II for every weight: cycle travel time and energy (velocity tuned = 100%).

    Sums over a cycle with failed segments are marked "incomplete" (they leave those segments out).
    With objective electrical the energy is the electrical energy in kJ (:func:`format_electrical_comparison`).
    """
    if "objective" in totals and (totals["objective"] == "electrical").any():
        return format_electrical_comparison(station, totals)
    out = [f"{station}: velocity tuned vs optimised, summed over the segments (paper Table II)"]
    out.append(f"{'c_e':>8}  {'method':<15} {'cycle travel time':>18} {'energy':>9} {'electrical':>18} "
               f"{'failed':>7} {'fallbacks':>9}")
    for ce, g in totals.groupby("c_e", sort=True):
        base = g[g["method"] == "velocity_tuned"].iloc[0]
        for _, r in g.iterrows():
            rel = 100 * r["energy_nm2s"] / base["energy_nm2s"] if base["energy_nm2s"] > 0 else np.nan
            tt = f"{r['cycle_travel_time_s']:.2f} s" if np.isfinite(r["cycle_travel_time_s"]) else "-"
            el = f"{r['electrical_energy_j'] / 1e3:.2f} kJ" if np.isfinite(r["electrical_energy_j"]) else "-"
            if r["method"] == "optimized":
                tt += f" ({_pct(r['travel_time_change_pct'], '+.1f')})"
                el += f" ({_pct(r['electrical_energy_change_pct'], '+.1f')})"
            line = (f"{ce:>8.0e}  {r['method']:<15} {tt:>18} {_pct(rel, '.1f'):>9} {el:>18} "
                    f"{r['failed']:>7d} {r['fallbacks']:>9d}")
            out.append(line + ("  incomplete" if not r["complete"] else ""))
    first = totals.iloc[0] if len(totals) else None
    if first is not None and np.isfinite(first["approach_depart_time_s"]):
        bad = int(first["approach_depart_failed"])
        out.append(f"approach and depart moves at the welds: {first['approach_depart_time_s']:.2f} s more per cycle "
                   "(time-optimal, every weight)" + (f", {bad} failed" if bad else ""))
    return "\n".join(out)


def format_electrical_comparison(station: str, st: pd.DataFrame) -> str:
    """Table II of the electrical objective: cycle travel time, electrical energy per cycle in kJ (velocity
    tuned = 100%) and per year, for every c_el."""
    cur = st["currency"].iloc[0] if "currency" in st and len(st) else ""
    out = [f"{station}: velocity tuned vs optimised, objective T + c_el E_el, summed over the segments "
           "(paper Table II, electrical energy)"]
    out.append(f"{'c_el':>8}  {'method':<15} {'cycle travel time':>18} {'energy per cycle':>22} "
               f"{'per year':>13} {'cost/year':>12} {'failed':>7} {'fallbacks':>9}")
    for ce, g in st.groupby("c_e", sort=True):
        base = g[g["method"] == "velocity_tuned"].iloc[0]
        for _, r in g.iterrows():
            e = r["electrical_energy_j"]
            rel = 100 * e / base["electrical_energy_j"] if base["electrical_energy_j"] > 0 else np.nan
            tt = f"{r['cycle_travel_time_s']:.2f} s" if np.isfinite(r["cycle_travel_time_s"]) else "-"
            el = f"{e / 1e3:.2f} kJ ({_pct(rel, '.1f')})" if np.isfinite(e) else "-"
            if r["method"] == "optimized":
                tt += f" ({_pct(r['travel_time_change_pct'], '+.1f')})"
            yr = f"{r['energy_mwh_per_year']:.2f} MWh" if np.isfinite(r["energy_mwh_per_year"]) else "-"
            cost = f"{r['energy_cost_per_year']:.0f} {cur}" if np.isfinite(r["energy_cost_per_year"]) else "-"
            line = (f"{ce:>8.0e}  {r['method']:<15} {tt:>18} {el:>22} {yr:>13} {cost:>12} "
                    f"{r['failed']:>7d} {r['fallbacks']:>9d}")
            out.append(line + ("  incomplete" if not r["complete"] else ""))
    return "\n".join(out)


# -- Pareto front --------------------------------------------------------------------------
def _non_dominated(t: np.ndarray, e: np.ndarray) -> np.ndarray:
    keep = np.ones(len(t), bool)
    for i in range(len(t)):
        others = (t <= t[i]) & (e <= e[i]) & ((t < t[i]) | (e < e[i]))
        keep[i] = not others.any()
    return keep


def front(pareto: pd.DataFrame, method: str = "optimized", energy: str = "energy_nm2s") -> pd.DataFrame:
    """The complete, non-dominated points of one method in (cycle travel time, ``energy``), fastest first."""
    g = pareto[(pareto["method"] == method) & pareto["complete"]]
    g = g[np.isfinite(g[energy].to_numpy(float))]
    keep = _non_dominated(g["cycle_travel_time_s"].to_numpy(float), g[energy].to_numpy(float))
    return g[keep].sort_values("cycle_travel_time_s")


def objective_energy(objective: str) -> str:
    """The energy column an objective trades against time: energy_nm2s (paper) or electrical_energy_j."""
    return "electrical_energy_j" if objective == "electrical" else "energy_nm2s"


def pareto_table(station: pd.DataFrame) -> pd.DataFrame:
    """The points of the c_e sweep for both methods, with the Pareto-optimal ones flagged per method
    (in the energy of the station's objective)."""
    objective = str(station["objective"].iloc[0]) if "objective" in station and len(station) else "paper"
    df = station[["method", "c_e", "cycle_travel_time_s", "energy_nm2s", "electrical_energy_j", "complete"]].copy()
    df["pareto_optimal"] = False
    df["objective"] = objective
    for m in METHODS:
        df.loc[front(df, m, objective_energy(objective)).index, "pareto_optimal"] = True
    order = {m: i for i, m in enumerate(METHODS)}
    return (df.assign(_o=df["method"].map(order)).sort_values(["_o", "c_e"], kind="stable")
            .drop(columns="_o").reset_index(drop=True)[PARETO.names])


def tradeoff(pareto: pd.DataFrame, longer: float = 0.10, energy: str = "energy_nm2s") -> dict | None:
    """How much energy a ``longer`` (10%) longer cycle than the fastest optimised point saves.

    Interpolated linearly along the optimised Pareto front in (travel time,
    ``energy``), :func:`front`. Returns None with fewer than two front points; ``within`` is
    False when the longer time lies beyond the slowest point of the sweep, and
    the saving is then the one of the slowest point (at its smaller time stretch).
    """
    f = front(pareto, "optimized", energy)
    if len(f) < 2:
        return None
    t = f["cycle_travel_time_s"].to_numpy(float)
    e = f[energy].to_numpy(float)
    target = (1.0 + longer) * t[0]
    within = bool(target <= t[-1])
    t_at = target if within else t[-1]
    e_at = float(np.interp(t_at, t, e))
    return {"fastest_time_s": float(t[0]), "fastest_energy": float(e[0]), "time_s": float(t_at),
            "energy": e_at, "longer_pct": float(100.0 * (t_at / t[0] - 1.0)),
            "saving_pct": float(100.0 * (1.0 - e_at / e[0])),
            "within": within, "measure": energy}


def tradeoff_text(tr: dict | None, longer: float = 0.10) -> str:
    if tr is None:
        return "trade-off: fewer than two optimised Pareto points"
    what = "energy (u^T u)" if tr["measure"] == "energy_nm2s" else "electrical energy"
    if tr["within"]:
        return (f"{100 * longer:.0f}% longer travel time than the fastest point ({tr['fastest_time_s']:.2f} s -> "
                f"{tr['time_s']:.2f} s) saves {tr['saving_pct']:.0f}% {what}")
    return (f"the sweep reaches only {tr['longer_pct']:.1f}% longer travel time than the fastest point, "
            f"saving {tr['saving_pct']:.0f}% {what}; add larger c_e for the {100 * longer:.0f}% point")


# -- across stations -----------------------------------------------------------------------
def summary_table(stations: dict[tuple[str, str], pd.DataFrame]) -> pd.DataFrame:
    """One row per station, scenario and c_e, both methods side by side (:data:`~ecomotion.results.columns.SUMMARY`)."""
    rows = []
    for (name, scenario), totals in stations.items():
        for ce, g in totals.groupby("c_e", sort=True):
            vt = g[g["method"] == "velocity_tuned"].iloc[0]
            op = g[g["method"] == "optimized"].iloc[0]
            r = {"station": name, "scenario": scenario, "c_e": float(ce), "segments": int(vt["segments"]),
                 "complete": bool(vt["complete"] and op["complete"]), "failed": int(vt["failed"] + op["failed"]),
                 "fallbacks": int(op["fallbacks"])}
            for k, short in (("cycle_travel_time_s", "cycle_travel_time_s"), ("energy_nm2s", "energy_nm2s"),
                             ("electrical_energy_j", "electrical_energy_j")):
                r[f"velocity_tuned_{short}"] = float(vt[k])
                r[f"optimized_{short}"] = float(op[k])
            for k in ("travel_time_change_pct", "energy_change_pct", "electrical_energy_change_pct"):
                r[k] = float(op[k])
            r["takt_s"] = float(vt.get("takt_s", np.nan))
            for k in ("cycle_time_s", "takt_margin_s"):
                r[f"velocity_tuned_{k}"] = float(vt.get(k, np.nan))
                r[f"optimized_{k}"] = float(op.get(k, np.nan))
            r["objective"] = vt.get("objective", "paper")
            for k in ("electrical_energy_kj", "energy_mwh_per_year"):
                r[f"velocity_tuned_{k}"] = float(vt.get(k, np.nan))
                r[f"optimized_{k}"] = float(op.get(k, np.nan))
            r["saving_mwh_per_year"] = float(vt.get("energy_mwh_per_year", np.nan) - op.get("energy_mwh_per_year", np.nan))
            r["saving_cost_per_year"] = float(vt.get("energy_cost_per_year", np.nan)
                                              - op.get("energy_cost_per_year", np.nan))
            r["currency"] = vt.get("currency", "")
            r["saving_co2_t_per_year"] = float(vt.get("co2_t_per_year", np.nan) - op.get("co2_t_per_year", np.nan))
            r["wrist_travel_change_pct"] = float(op.get("wrist_travel_change_pct", np.nan))
            r["wrist_reversal_ratio"] = float(op.get("wrist_reversal_ratio", np.nan))
            r["wrist_criteria"] = str(op.get("wrist_criteria", ""))
            r["dynamics"] = str(vt.get("dynamics", ""))
            rows.append(r)
    return pd.DataFrame(rows, columns=SUMMARY.names)


# -- HTML for the report -------------------------------------------------------------------
_CSS = """<style>
body{font-family:sans-serif;font-size:13px;margin:1em}
table{border-collapse:collapse;margin:0.5em 0 1.5em 0}
th,td{border:1px solid #ccc;padding:2px 6px;text-align:right;white-space:nowrap}
th{background:#eee;white-space:normal;text-align:center}
td.t{text-align:left}
td.w{text-align:left;white-space:normal;min-width:20em}
caption{text-align:left;font-weight:bold;padding:4px 0}
.bad{color:#b00}
</style>"""


def _fmt(v):
    if isinstance(v, (bool, np.bool_)):
        return "yes" if v else "no"
    if isinstance(v, (float, np.floating)):
        if not np.isfinite(v):
            return ""
        a = abs(v)
        return f"{v:.3g}" if (a >= 1e5 or (0 < a < 1e-2)) else f"{v:.3f}".rstrip("0").rstrip(".")
    return html.escape(str(v))


def html_table(df: pd.DataFrame, caption: str, columns: dict[str, str] | None = None) -> str:
    """A plain HTML table; column headers carry their description as a tooltip."""
    cols = list(df.columns)
    head = "".join(f'<th title="{html.escape((columns or {}).get(c, ""))}">{html.escape(c).replace("_", "_<wbr>")}</th>'
                   for c in cols)
    body = []
    for _, r in df.iterrows():
        bad = ("valid" in r and not r["valid"]) or ("complete" in r and not r["complete"])
        cls = ' class="bad"' if bad else ""
        cells = []
        for c in cols:
            v = r[c]
            kind = ' class="w"' if c == "reason" else (' class="t"' if isinstance(v, str) else "")
            cells.append(f"<td{kind}>{_fmt(v)}</td>")
        body.append(f"<tr{cls}>" + "".join(cells) + "</tr>")
    return f"<table><caption>{html.escape(caption)}</caption><tr>{head}</tr>{''.join(body)}</table>"


def program_table(replays: list[pd.DataFrame]) -> pd.DataFrame | None:
    """The robot programs' replay rows for the review page: the whole cycle of every format and weight,
    and every refused piece, with ``valid`` (ok) for the colouring; None without any."""
    frames = [df for df in replays if df is not None and len(df)]
    if not frames:
        return None
    df = pd.concat(frames, ignore_index=True)
    df = df[(df["piece"] < 0) | (df["status"] != "ok")]
    return df.assign(valid=df["status"].eq("ok")).reset_index(drop=True)


def station_html(title: str, description: str, station: pd.DataFrame, segments: pd.DataFrame,
                 notes: list[str] = (), extra: tuple = ()) -> str:
    """The station's tables as one self-contained HTML page (rows in red: failed or incomplete); ``extra``:
    further (table, caption, column meanings) after the segments (approach moves, the weld orders)."""
    seg_cols = [c for c in SEGMENTS.names if c not in ("reason",)] + ["reason"]
    parts = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>{_CSS}</head><body>",
             f"<h2>{html.escape(title)}</h2><p>{html.escape(description)}</p>"]
    parts += [f"<p>{html.escape(n)}</p>" for n in notes]
    parts.append(html_table(station, "Cycle totals per energy weight and method", STATION.meanings))
    order = segments.assign(_m=segments["method"].map({m: i for i, m in enumerate(METHODS)}))
    order = order.sort_values(["c_e", "segment", "_m"], kind="stable")
    parts.append(html_table(order[seg_cols], "Segments (velocity tuned, then optimised)", SEGMENTS.meanings))
    parts += [html_table(df, caption, meanings) for df, caption, meanings in extra if df is not None and len(df)]
    parts.append("</body></html>")
    return "\n".join(parts)


def summary_html(summary: pd.DataFrame) -> str:
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>Station summary</title>{_CSS}</head><body>"
            "<h2>Stations compared (line-balancing review)</h2>"
            + html_table(summary, "One row per station, scenario and energy weight", SUMMARY.meanings)
            + "</body></html>")
