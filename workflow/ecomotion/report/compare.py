"""Two station results side by side: per segment and in total, and what changed in their inputs.

A and B are two scenarios of one station (the rule ``compare_scenarios``, config ``compare``) or the
same station in two result trees (``workflow/scripts/compare_scenarios.py A/results B/results``).
:func:`comparison_table` pairs their segment rows by weight, method and the segment's two ends (so
that a changed weld order pairs the same moves), with one cycle row per weight and method from the
station tables; :func:`input_changes` lists every entry of their prepared records that differs (the
station file as checked with the scenario applied, the scenario's overrides, the digests of robot,
tool and cell and of every file they read, the dynamics); :func:`comparison_html` is the page.
"""

from __future__ import annotations

import json

import numpy as np
import pandas as pd

from ..results.columns import COMPARISON, COMPARISON_INPUTS
from .html import Col, esc, finite, num, page, table

KEYS = ["c_e", "method", "start", "end"]
SIDE = {"status": "status", "valid": "valid", "travel_time_s": "travel_time_s", "energy_nm2s": "energy_nm2s",
        "electrical_energy_j": "electrical_energy_j", "min_clearance_m": "min_clearance_m",
        "peak_torque_ratio": "peak_torque_ratio"}
CHANGES = {"travel_time_change_pct": "travel_time_s", "energy_change_pct": "energy_nm2s",
           "electrical_energy_change_pct": "electrical_energy_j"}
METHOD_ORDER = {"velocity_tuned": 0, "optimized": 1}
# entries of a prepared record that are its inputs (the rest is derived from them: configurations, segments)
INPUT_SECTIONS = ("overrides", "definition", "digests", "files", "motors")


def _change(b, a) -> float:
    return float(100.0 * (b / a - 1.0)) if finite(a) and finite(b) and a > 0 else np.nan


def _cycle_rows(seg: pd.DataFrame, st: pd.DataFrame) -> pd.DataFrame:
    """One row per weight and method for the whole cycle: the station table's sums, the segments' extremes."""
    rows = []
    for _, r in st.iterrows():
        g = seg[(seg["c_e"] == r["c_e"]) & (seg["method"] == r["method"])]
        rows.append({"c_e": float(r["c_e"]), "method": r["method"], "start": "cycle", "end": "", "segment": -1,
                     "status": "complete" if r["complete"] else "incomplete", "valid": bool(r["complete"]),
                     "travel_time_s": float(r["cycle_travel_time_s"]), "energy_nm2s": float(r["energy_nm2s"]),
                     "electrical_energy_j": float(r["electrical_energy_j"]),
                     "min_clearance_m": float(g["min_clearance_m"].min()) if len(g) else np.nan,
                     "peak_torque_ratio": float(g["peak_torque_ratio"].max()) if len(g) else np.nan,
                     "cycle_time_s": float(r["cycle_time_s"])})
    return pd.DataFrame(rows)


def _side(seg: pd.DataFrame, st: pd.DataFrame) -> pd.DataFrame:
    s = seg[KEYS + ["segment"] + list(SIDE)].assign(cycle_time_s=np.nan)
    return pd.concat([_cycle_rows(seg, st), s], ignore_index=True) if len(st) else s


def comparison_table(seg_a: pd.DataFrame, seg_b: pd.DataFrame, st_a: pd.DataFrame, st_b: pd.DataFrame) -> pd.DataFrame:
    """A against B (:data:`~ecomotion.results.columns.COMPARISON`): one row per weight, method and segment
    (its two ends), and per weight and method one for the cycle (segment -1); a row only one side has
    keeps the other's columns empty (status ``missing``)."""
    a, b = _side(seg_a, st_a), _side(seg_b, st_b)
    m = a.merge(b, on=KEYS, how="outer", suffixes=("_a", "_b"))
    out = pd.DataFrame({k: m[k] for k in KEYS})
    out["segment"] = m["segment_a"].fillna(m["segment_b"]).astype(int)
    out["b_segment"] = m["segment_b"].fillna(-2).astype(int)
    for side in ("a", "b"):
        present = m[f"segment_{side}"].notna()
        out[f"{side}_status"] = m[f"status_{side}"].where(present, "missing")
        out[f"{side}_valid"] = m[f"valid_{side}"].where(present, False).astype(bool)
        for c in ("travel_time_s", "energy_nm2s", "electrical_energy_j", "min_clearance_m", "peak_torque_ratio",
                  "cycle_time_s"):
            out[f"{side}_{c}"] = m[f"{c}_{side}"].astype(float)
    for k, c in CHANGES.items():
        out[k] = [_change(y, x) for x, y in zip(out[f"a_{c}"], out[f"b_{c}"])]
    out["cycle_time_change_pct"] = [_change(y, x) for x, y in zip(out["a_cycle_time_s"], out["b_cycle_time_s"])]
    out["status_changed"] = out["a_status"] != out["b_status"]
    out = out.assign(_m=out["method"].map(METHOD_ORDER).fillna(2))
    out = out.sort_values(["c_e", "_m", "segment", "start", "end"], kind="stable").drop(columns="_m")
    return out.reset_index(drop=True)[COMPARISON.names]


def _flatten(v, prefix: str, out: dict) -> None:
    if isinstance(v, dict):
        for k in sorted(v, key=str):
            _flatten(v[k], f"{prefix}.{k}" if prefix else str(k), out)
    elif isinstance(v, list) and v and all(isinstance(x, (dict, list)) for x in v):
        for i, x in enumerate(v):
            _flatten(x, f"{prefix}[{i}]", out)
    else:
        out[prefix] = json.dumps(v, sort_keys=True)


def record_inputs(record: dict) -> dict[str, str]:
    """The inputs of a prepared record (``prepare_station/station.json``) as dotted paths -> JSON values."""
    out: dict[str, str] = {}
    for k in INPUT_SECTIONS:
        _flatten(record.get(k), k, out)
    out["settings.dynamics"] = json.dumps((record.get("settings") or {}).get("dynamics", ""))
    return out


def input_changes(record_a: dict, record_b: dict) -> pd.DataFrame:
    """Every input that differs between the two prepared records (:data:`~ecomotion.results.columns.COMPARISON_INPUTS`):
    a value only one side has is empty on the other."""
    a, b = record_inputs(record_a), record_inputs(record_b)
    rows = [COMPARISON_INPUTS.row(item=k, a=a.get(k, ""), b=b.get(k, "")) for k in sorted(set(a) | set(b))
            if a.get(k) != b.get(k)]
    return pd.DataFrame(rows, columns=COMPARISON_INPUTS.names)


def format_totals(title: str, labels: tuple[str, str], cmp: pd.DataFrame, changes: pd.DataFrame) -> str:
    """The cycle rows as text lines, and how many inputs changed (the job's log)."""
    out = [f"{title} (A = {labels[0]}, B = {labels[1]}): {len(changes)} inputs differ"]
    for _, r in cmp[cmp["segment"] == -1].iterrows():
        head = f"  c_e {r['c_e']:<8g} {r['method']:<15} "
        missing = [s.upper() for s in ("a", "b") if r[f"{s}_status"] == "missing"]
        if missing:
            out.append(head + f"only in {'B' if missing == ['A'] else 'A'} (cycle {num(r['a_cycle_time_s'])}"
                       f"{num(r['b_cycle_time_s'])} s)")
            continue
        out.append(head + f"cycle {num(r['a_cycle_time_s'])} -> {num(r['b_cycle_time_s'])} s, travel "
                   f"{num(r['travel_time_change_pct'], '+.1f')}%, energy {num(r['energy_change_pct'], '+.1f')}%, "
                   f"electrical {num(r['electrical_energy_change_pct'], '+.1f')}%")
    return "\n".join(out)


def _g(key):
    return lambda r: r.get(key)


def _mm(key):
    return lambda r: 1e3 * r[key] if finite(r.get(key)) else np.nan


def _signed(v):
    return format(float(v), "+.1f") if finite(v) else ""


def _statuses(r) -> str:
    return r["a_status"] if r["a_status"] == r["b_status"] else f"{r['a_status']} / {r['b_status']}"


def _changed(r):
    return "bad" if r["status_changed"] else ""


def _cols(first: list[Col], labels) -> list[Col]:
    a, b = labels
    return first + [
        Col(f"Travel time A [s]", _g("a_travel_time_s"), ".3f", f"A = {a}"),
        Col(f"Travel time B [s]", _g("b_travel_time_s"), ".3f", f"B = {b}"),
        Col("Time change [%]", _g("travel_time_change_pct"), _signed, "B against A"),
        Col("Energy ∫uᵀu dt A [N²m²s]", _g("a_energy_nm2s"), ".3g"),
        Col("Energy ∫uᵀu dt B [N²m²s]", _g("b_energy_nm2s"), ".3g"),
        Col("Energy change [%]", _g("energy_change_pct"), _signed, "B against A"),
        Col("Electrical A [J]", _g("a_electrical_energy_j"), ".0f"),
        Col("Electrical B [J]", _g("b_electrical_energy_j"), ".0f"),
        Col("Electrical change [%]", _g("electrical_energy_change_pct"), _signed, "B against A"),
        Col("Smallest clearance A [mm]", _mm("a_min_clearance_m"), ".1f"),
        Col("Smallest clearance B [mm]", _mm("b_min_clearance_m"), ".1f"),
        Col("Peak torque / limit A", _g("a_peak_torque_ratio"), ".3f"),
        Col("Peak torque / limit B", _g("b_peak_torque_ratio"), ".3f"),
        Col("Status A / B", _statuses, tip="one word where both agree", cls=_changed)]


def comparison_html(title: str, label_a: str, label_b: str, cmp: pd.DataFrame, changes: pd.DataFrame,
                    max_inputs: int = 300) -> str:
    """The comparison as one self-contained page: the inputs that differ, the cycle, every segment."""
    labels = (label_a, label_b)
    body = [f"<h1>{esc(title)}</h1>", f'<p class="meta">A = {esc(label_a)}, B = {esc(label_b)}; changes are B '
            "against A. Rows in red: a status differs.</p>", "<h2>What changed in the inputs</h2>"]
    if len(changes):
        shown = changes.head(max_inputs).to_dict("records")
        body.append(table(shown, [Col("Input", _g("item"), tip="a path into the prepared record (station.json)"),
                                  Col("A", _g("a"), cls=lambda r: "w"), Col("B", _g("b"), cls=lambda r: "w")],
                          ident="inputs"))
        if len(changes) > max_inputs:
            body.append(f"<p class='meta'>... and {len(changes) - max_inputs} more (inputs.parquet)</p>")
    else:
        body.append("<p>None: the same station file as checked, scenario, robot, tool, cell and files.</p>")
    cyc = cmp[cmp["segment"] == -1]
    body += ["<h2>The cycle per weight and method</h2>",
             table(cyc.to_dict("records"),
                   _cols([Col("Energy weight c_e", _g("c_e"), "g"),
                          Col("Method", lambda r: r["method"].replace("_", " ")),
                          Col("Cycle time A [s]", _g("a_cycle_time_s"), ".2f"),
                          Col("Cycle time B [s]", _g("b_cycle_time_s"), ".2f"),
                          Col("Cycle time change [%]", _g("cycle_time_change_pct"), _signed)], labels),
                   ident="cycle", bad=lambda r: r["status_changed"])]
    seg = cmp[cmp["segment"] >= 0]
    first = [Col("Segment", lambda r: f"seg{int(r['segment']):02d}"), Col("From", _g("start")), Col("To", _g("end"))]
    for i, ((ce, method), g) in enumerate(seg.groupby(["c_e", "method"], sort=False)):
        body.append(f"<details{' open' if i == 0 else ''}><summary>Segments at c_e = {ce:g}, "
                    f"{esc(method.replace('_', ' '))} ({len(g)})</summary>"
                    + table(g.to_dict("records"), _cols(first, labels), sortable=True,
                            bad=lambda r: r["status_changed"]) + "</details>")
    return page(title, body)
