"""Station tables from the per-segment summaries and trajectories (pure pandas and numpy).

segments (one row per segment, weight and method), station (one row per
weight and method), pareto (the points of the c_e sweep and the front), the
cross-station summary, the Table II comparison as text, and the same tables
rendered as HTML for the Snakemake report. Every column is listed below with
its meaning and documented in the README; names carry their units.
"""

from __future__ import annotations

import html

import numpy as np
import pandas as pd

from ..energy import Motors, electrical_energy
from ..statuses import OPTIMIZED_VALID, TUNED_VALID

METHODS = ("velocity_tuned", "optimized")
VALID = {"velocity_tuned": TUNED_VALID, "optimized": OPTIMIZED_VALID}

SEGMENT_COLUMNS = {
    "segment": "segment index in the cycle (0: home to the first weld)",
    "start": "name of the start point (home or a weld)",
    "end": "name of the end point",
    "c_e": "energy weight in J = integral of (1 + c_e u^T u) dt [1/(N^2 m^2)]",
    "method": "velocity_tuned (step ii) or optimized (step iii)",
    "status": "ok (velocity tuned); converged, max_iterations, stalled or fallback (optimised); failed",
    "valid": "the trajectory exists and passed every check with its method's own result",
    "fallback": "optimised row whose motion is the velocity-tuned one (the optimisation failed a check)",
    "reason": "why a segment failed or fell back (empty otherwise)",
    "travel_time_s": "duration of the motion [s]",
    "energy_nm2s": "the paper's energy measure, integral of u^T u dt (midpoint rule) [N^2 m^2 s]",
    "electrical_energy_j": "electrical energy estimate of the motor model (ecomotion/energy.py) [J]",
    "copper_loss_j": "of which copper losses in the motor windings [J]",
    "objective": "J = travel time + sum h c_e u^T u [s]",
    "min_clearance_m": "smallest clearance phi along the continuous motion (certified checks) [m]",
    "peak_velocity_ratio": "largest |qd| / qd_max over the motion and the joints (1 ms samples) [-]",
    "peak_torque_ratio": "largest |u| / u_max over the motion and the joints (1 ms samples, RNEA) [-]",
    "phases": "number of phases (linear pieces of the planned path) [-]",
    "path_vertices": "vertices of the planned path [-]",
    "iterations": "solver iterations (the cone program's for velocity tuning; accepted trust-region steps for "
                  "the optimisation) [-]",
    "rejected": "optimised rows: trust-region steps rejected (certificate failed or objective increased) [-]",
    "solver_iterations": "optimised rows: iterations of the subproblem solver (IPOPT) over all steps [-]",
    "stretch": "optimised rows: uniform time stretch applied after the iteration so that the limits hold "
               "densely (1: none) [-]",
    "solve_time_s": "wall time of the solve [s]",
}
STATION_COLUMNS = {
    "c_e": "energy weight [1/(N^2 m^2)]",
    "method": "velocity_tuned or optimized",
    "segments": "segments in the cycle [-]",
    "complete": "every segment and every approach/depart move has a trajectory (the sums cover the whole cycle)",
    "failed": "segments without a trajectory [-]",
    "fallbacks": "optimised segments that fell back to the velocity-tuned motion [-]",
    "cycle_travel_time_s": "travel time between the welds, summed over the segments (depart point to the next "
                           "approach point) [s]",
    "approach_depart_time_s": "approach and depart moves of all welds, time-optimal (c_e = 0), the same on every "
                              "row [s]",
    "approach_depart_failed": "approach and depart moves without a verified trajectory [-]",
    "cycle_time_s": "cycle_travel_time_s + approach_depart_time_s; welding (process) time is not modelled [s]",
    "energy_nm2s": "integral of u^T u dt, summed over the segments [N^2 m^2 s]",
    "electrical_energy_j": "electrical energy estimate, summed over the segments [J]",
    "copper_loss_j": "of which copper losses [J]",
    "travel_time_change_pct": "optimised against velocity tuned at the same c_e, over the segments both have [%] "
                              "(empty on velocity-tuned rows)",
    "energy_change_pct": "the same for energy_nm2s [%]",
    "electrical_energy_change_pct": "the same for electrical_energy_j [%]",
}
PARETO_COLUMNS = {
    "method": "velocity_tuned or optimized",
    "c_e": "energy weight [1/(N^2 m^2)]",
    "cycle_travel_time_s": "travel time of the cycle [s]",
    "energy_nm2s": "integral of u^T u dt over the cycle [N^2 m^2 s]",
    "electrical_energy_j": "electrical energy estimate of the cycle [J]",
    "complete": "every segment has a trajectory",
    "pareto_optimal": "no other complete point of the same method is at least as fast and as low in energy_nm2s",
}
SUMMARY_COLUMNS = {
    "station": "station name",
    "scenario": "scenario name (config scenarios)",
    "c_e": "energy weight [1/(N^2 m^2)]",
    "segments": "segments in the cycle [-]",
    "complete": "both methods have a trajectory for every segment",
    "failed": "segments without a trajectory, both methods together [-]",
    "fallbacks": "optimised segments that fell back to the velocity-tuned motion [-]",
    "velocity_tuned_cycle_travel_time_s": "cycle travel time, velocity tuned [s]",
    "optimized_cycle_travel_time_s": "cycle travel time, optimised [s]",
    "travel_time_change_pct": "optimised against velocity tuned, over the segments both have [%]",
    "velocity_tuned_energy_nm2s": "integral of u^T u dt over the cycle, velocity tuned [N^2 m^2 s]",
    "optimized_energy_nm2s": "the same, optimised [N^2 m^2 s]",
    "energy_change_pct": "optimised against velocity tuned [%]",
    "velocity_tuned_electrical_energy_j": "electrical energy estimate of the cycle, velocity tuned [J]",
    "optimized_electrical_energy_j": "the same, optimised [J]",
    "electrical_energy_change_pct": "optimised against velocity tuned [%]",
}


#: Columns of a station's approach/depart table (``approach_moves/moves.parquet``), the fields of
#: :class:`ecomotion.approach.MoveResult` but its trajectory.
MOVE_COLUMNS = {
    "weld": "weld name",
    "move": "approach (approach point -> weld) or depart (weld -> depart point, the same point)",
    "status": "ok (verified) or failed",
    "reason": "why it failed (empty otherwise)",
    "distance_m": "length of the straight TCP line along the weld normal [m]",
    "exempt_m": "stretch at the weld, along the normal, where the tip is exempt against the touched bodies "
                "(d_c + 5 mm; 0: nothing touched) [m]",
    "touched": "cell bodies the tip touches at the weld, and those behind them (comma separated)",
    "pieces": "straight joint-space pieces of the path (the robot rests between pieces) [-]",
    "line_deviation_m": "largest distance of the TCP from the straight line, samples <= 0.5 mm apart [m]",
    "line_rotation_rad": "largest angle of the TCP orientation from the weld's along the line [rad]",
    "travel_time_s": "duration of the move, time-optimal along its path (step ii at c_e = 0) [s]",
    "exempt_time_s": "of which in the exempt stretch [s]",
    "min_clearance_m": "smallest clearance of the whole robot and tool outside the exempt stretch "
                       "(certified checks) [m]",
    "min_clearance_exempt_m": "smallest clearance in the exempt stretch, every pair but tip x touched "
                              "(certified checks) [m]",
    "peak_velocity_ratio": "largest |qd| / qd_max (1 ms samples) [-]",
    "peak_torque_ratio": "largest |u| / u_max (1 ms samples, RNEA) [-]",
    "solver_status": "the cone programs' status (optimal, acceptable; not_solved where none ran)",
}


def _change(new, base) -> float:
    return float(100.0 * (new / base - 1.0)) if base and np.isfinite(base) and base > 0 else np.nan


# -- segments ------------------------------------------------------------------------------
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
                   names: list[tuple[str, str]], electrical: pd.DataFrame | None = None) -> pd.DataFrame:
    """One row per segment, energy weight and method, with the columns of :data:`SEGMENT_COLUMNS`."""
    df = pd.concat([tuned, optimized], ignore_index=True)
    df["start"] = [names[int(s)][0] for s in df["segment"]]
    df["end"] = [names[int(s)][1] for s in df["segment"]]
    p = plans.set_index("segment")
    df["path_vertices"] = [int(p.loc[s, "vertices"]) for s in df["segment"]]
    df["valid"] = [st in VALID[m] for st, m in zip(df["status"], df["method"])]
    df["fallback"] = (df["method"] == "optimized") & (df["status"] == "fallback")
    df["reason"] = df["reason"].fillna("") if "reason" in df else ""
    if electrical is not None and len(electrical):
        df = df.merge(electrical, on=["segment", "c_e", "method"], how="left")
    for c in SEGMENT_COLUMNS:
        if c not in df:
            df[c] = np.nan
    return df[list(SEGMENT_COLUMNS)].sort_values(["c_e", "method", "segment"], kind="stable").reset_index(drop=True)


# -- station -------------------------------------------------------------------------------
def _has(s: pd.DataFrame) -> pd.Series:
    return ~(s["status"].eq("failed") | s["travel_time_s"].isna())


def station_table(seg: pd.DataFrame, moves: pd.DataFrame | None = None) -> pd.DataFrame:
    """One row per energy weight and method: cycle sums and the optimised change against velocity tuned.

    The changes are taken over the segments that both methods have (all of them unless one failed).
    ``moves``: the approach/depart table (:data:`MOVE_COLUMNS`); without it the
    approach/depart columns are empty (unknown), with an empty one (no approach moves) they are 0.
    """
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
            r |= {"approach_depart_time_s": move_time, "approach_depart_failed": move_failed,
                  "cycle_time_s": r["cycle_travel_time_s"] + move_time}
            r |= {"travel_time_change_pct": np.nan, "energy_change_pct": np.nan, "electrical_energy_change_pct": np.nan}
            if m == "optimized":
                common = both[both].index
                a, b = per["optimized"].loc[common], per["velocity_tuned"].loc[common]
                for key, c in (("travel_time_change_pct", "travel_time_s"), ("energy_change_pct", "energy_nm2s"),
                               ("electrical_energy_change_pct", "electrical_energy_j")):
                    r[key] = _change(a[c].sum(min_count=1), b[c].sum(min_count=1))
            rows.append(r)
    return pd.DataFrame(rows, columns=list(STATION_COLUMNS))


def _pct(v: float, fmt: str) -> str:
    return format(v, fmt) + "%" if np.isfinite(v) else "-"


def format_comparison(station: str, st: pd.DataFrame) -> str:
    """The paper's Table II for every weight: cycle travel time and energy (velocity tuned = 100%).

    Sums over a cycle with failed segments are marked "incomplete" (they leave those segments out).
    """
    out = [f"{station}: velocity tuned vs optimised, summed over the segments (paper Table II)"]
    out.append(f"{'c_e':>8}  {'method':<15} {'cycle travel time':>18} {'energy':>9} {'electrical':>18} "
               f"{'failed':>7} {'fallbacks':>9}")
    for ce, g in st.groupby("c_e", sort=True):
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
    first = st.iloc[0] if len(st) else None
    if first is not None and np.isfinite(first["approach_depart_time_s"]):
        bad = int(first["approach_depart_failed"])
        out.append(f"approach and depart moves at the welds: {first['approach_depart_time_s']:.2f} s more per cycle "
                   "(time-optimal, every weight)" + (f", {bad} failed" if bad else ""))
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


def pareto_table(station: pd.DataFrame) -> pd.DataFrame:
    """The points of the c_e sweep for both methods, with the Pareto-optimal ones flagged per method."""
    df = station[["method", "c_e", "cycle_travel_time_s", "energy_nm2s", "electrical_energy_j", "complete"]].copy()
    df["pareto_optimal"] = False
    for m in METHODS:
        df.loc[front(df, m).index, "pareto_optimal"] = True
    order = {m: i for i, m in enumerate(METHODS)}
    return (df.assign(_o=df["method"].map(order)).sort_values(["_o", "c_e"], kind="stable")
            .drop(columns="_o").reset_index(drop=True)[list(PARETO_COLUMNS)])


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
    """One row per station, scenario and c_e, both methods side by side (:data:`SUMMARY_COLUMNS`)."""
    rows = []
    for (name, scenario), st in stations.items():
        for ce, g in st.groupby("c_e", sort=True):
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
            rows.append(r)
    return pd.DataFrame(rows, columns=list(SUMMARY_COLUMNS))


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


def station_html(title: str, description: str, station: pd.DataFrame, segments: pd.DataFrame,
                 notes: list[str] = (), moves: pd.DataFrame | None = None) -> str:
    """The station's tables as one self-contained HTML page (rows in red: failed or incomplete)."""
    seg_cols = [c for c in SEGMENT_COLUMNS if c not in ("reason",)] + ["reason"]
    parts = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>{_CSS}</head><body>",
             f"<h2>{html.escape(title)}</h2><p>{html.escape(description)}</p>"]
    parts += [f"<p>{html.escape(n)}</p>" for n in notes]
    parts.append(html_table(station, "Cycle totals per energy weight and method", STATION_COLUMNS))
    order = segments.assign(_m=segments["method"].map({m: i for i, m in enumerate(METHODS)}))
    order = order.sort_values(["c_e", "segment", "_m"], kind="stable")
    parts.append(html_table(order[seg_cols], "Segments (velocity tuned, then optimised)", SEGMENT_COLUMNS))
    if moves is not None and len(moves):
        parts.append(html_table(moves.assign(valid=moves["status"].eq("ok")), "Approach and depart moves at the welds",
                                MOVE_COLUMNS))
    parts.append("</body></html>")
    return "\n".join(parts)


def summary_html(summary: pd.DataFrame) -> str:
    return (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>Station summary</title>{_CSS}</head><body>"
            "<h2>Stations compared (line-balancing review)</h2>"
            + html_table(summary, "One row per station, scenario and energy weight", SUMMARY_COLUMNS)
            + "</body></html>")
