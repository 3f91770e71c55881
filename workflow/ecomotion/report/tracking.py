"""The tracking tables of a station: the tracked clearance against d_c per weight and controller (pandas).

From the rows of every weight's tracking job (:data:`~ecomotion.results.columns.TRACKING`): per
weight and controller the worst over segments and arms (:data:`~ecomotion.results.columns.TRACKING_STATION`),
per segment the worst arm (what the figure draws), and the HTML page of both.
"""

from __future__ import annotations

import html

import numpy as np
import pandas as pd

from ..results.columns import TRACKING, TRACKING_STATION
from .tables import _CSS, html_table

FLAGGED = ("flagged", "refused")


def simulated(rows: pd.DataFrame) -> pd.DataFrame:
    """The rows with a simulation (not the segments without a motion)."""
    return rows[rows["status"].isin(("ok", "diverged"))]


def worst_per_segment(rows: pd.DataFrame) -> pd.DataFrame:
    """Per weight, controller and segment the arm with the smallest tracked clearance (diverged first)."""
    r = simulated(rows).assign(_c=lambda d: np.where(d["status"].eq("diverged"), -np.inf, d["min_clearance_m"]))
    idx = r.groupby(["c_e", "controller", "segment"])["_c"].idxmin()
    return r.loc[idx].drop(columns="_c").sort_values(["c_e", "controller", "segment"]).reset_index(drop=True)


def station_tracking(rows: pd.DataFrame) -> pd.DataFrame:
    """One row per weight and controller (:data:`TRACKING_STATION`)."""
    out = []
    sim = simulated(rows)
    worst = worst_per_segment(rows)
    for (ce, ctrl), g in sim.groupby(["c_e", "controller"], sort=True):
        w = worst[(worst["c_e"] == ce) & (worst["controller"] == ctrl)]
        k = w["min_clearance_m"].idxmin() if w["status"].eq("ok").all() else w.index[w["status"].eq("diverged")][0]
        dc = float(g["clearance_required_m"].iloc[0])
        out.append(TRACKING_STATION.row(
            c_e=ce, controller=ctrl, segments=g["segment"].nunique(), arms=g["perturbation"].nunique(),
            max_tcp_deviation_m=g["max_tcp_deviation_m"].max(), max_joint_deviation_rad=g["max_joint_deviation_rad"].max(),
            planned_clearance_m=g["planned_clearance_m"].min(), worst_clearance_m=float(w["worst_clearance_m"].min()),
            worst_segment=int(w.loc[k, "segment"]), worst_perturbation=str(w.loc[k, "perturbation"]),
            clearance_required_m=dc, margin_m=float(w["worst_clearance_m"].min()) - dc,
            below_dc=int((w["worst_clearance_m"] < dc).sum()), flagged=int(w["verdict"].isin(FLAGGED).sum()),
            refused=int(w["verdict"].eq("refused").sum()),
            min_clearance_allowed_m=float(g["min_clearance_allowed_m"].iloc[0]),
            saturated_periods=int(g["saturated_periods"].sum()), diverged=int(g["status"].eq("diverged").sum())))
    return pd.DataFrame(out, columns=TRACKING_STATION.names)


def tracking_text(station: pd.DataFrame) -> list[str]:
    """A sentence per weight: what the tracked motions keep against d_c."""
    lines = []
    for ce, g in station.groupby("c_e", sort=True):
        parts = [f"{r.controller}: worst tracked clearance {1e3 * r.worst_clearance_m:.1f} mm "
                 f"(d_c {1e3 * r.clearance_required_m:.0f} mm, {r.below_dc} segments below d_c, {r.flagged} flagged), "
                 f"largest TCP deviation {1e3 * r.max_tcp_deviation_m:.1f} mm" for r in g.itertuples()]
        lines.append(f"c_e = {ce:g}: " + "; ".join(parts))
    return lines


def tracking_html(title: str, station: pd.DataFrame, rows: pd.DataFrame) -> str:
    """The station's tracking tables as one HTML page: per weight and controller, then per segment."""
    worst = worst_per_segment(rows)
    cols = ["c_e", "controller", "segment", "perturbation", "travel_time_s", "max_tcp_deviation_m",
            "end_tcp_deviation_m", "planned_clearance_m", "min_clearance_m", "clearance_loss_m", "closest_pair",
            "saturated_periods", "status", "verdict"]
    parts = [f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>{html.escape(title)}</title>{_CSS}</head><body>",
             f"<h2>{html.escape(title)}: tracking under model error</h2>"]
    parts += [f"<p>{html.escape(t)}</p>" for t in tracking_text(station)]
    parts.append(html_table(station, "Per weight and controller: the worst over segments and arms", TRACKING_STATION.meanings))
    parts.append(html_table(worst[cols], "Per segment: the arm with the smallest tracked clearance", TRACKING.meanings))
    parts.append("</body></html>")
    return "\n".join(parts)
