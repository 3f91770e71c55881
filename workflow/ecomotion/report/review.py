"""The review page of a run: one self-contained HTML file that opens on the stations' cycle times.

First screen: per station, scenario and weight the optimised cycle time against the takt, split into
its four parts (an inline SVG bar beside velocity tuning's), and what optimisation saves against
velocity tuning per cycle [s] and per year [kWh, currency, t CO2]; then the lines and the cells.
Below, per station: its Pareto figure, its cycle per weight, its segments ranked by travel time
(clearance beside d_c, torque ratios, status, links to each segment's joint plot, and to the 3D
playback of the weight's motion where the station's files name one)
its approach and depart moves, and its robot programs (each format's replay of the whole cycle per
weight, every refused and every slowed piece). Tables in, one string out (:func:`review_page`): the job reads
the files, nothing here touches one.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ..results.columns import CELL, MOVES, REPLAY, SEGMENTS, STATION
from .cycle_time import PARTS
from .html import Col, cycle_bar, esc, figure, finite, legend, link, num, page, relative, table
from .review_columns import bad_if_negative, cycle_parts, declared, in_mm, meaning, signed, value
from .review_lines import LineReview, line_figures, line_tables
from .tables import objective_energy, tradeoff, tradeoff_text


@dataclass
class StationReview:
    """What the page shows of one station and scenario: its tables and figures, and where its files are."""

    station: str
    scenario: str
    totals: pd.DataFrame  # report/station.parquet
    segments: pd.DataFrame  # report/segments.parquet
    moves: pd.DataFrame  # approach_moves/moves.parquet
    pareto: pd.DataFrame  # report/pareto.parquet
    pareto_png: bytes | None = None
    description: str = ""
    dynamics: str = ""
    clearance_m: float = float("nan")
    objective: str = "paper"
    links: dict = field(default_factory=dict)  # station_html, comparison, cspace, rate_limit: paths ('' none)
    weights: list = field(default_factory=list)  # per weight: c_e, segments (folder), tcp, export, playback (if any)
    programs: pd.DataFrame | None = None  # program/ce<c_e>/replay.parquet of every weight, one after the other

    @property
    def anchor(self) -> str:
        return f"st-{self.station}-{self.scenario}".replace(".", "_")

    @property
    def title(self) -> str:
        return f"{self.station} / {self.scenario}"

    def files(self, c_e: float) -> dict:
        return next((w for w in self.weights if np.isclose(w["c_e"], c_e, rtol=1e-12, atol=0)), {})


@dataclass
class CellReview:
    cell: str
    scenario: str
    table: pd.DataFrame  # cell/cell.parquet
    gantts: dict = field(default_factory=dict)  # c_e -> Gantt PNG


# -- the first screen ------------------------------------------------------------------------------------


def overview_rows(st: StationReview) -> list[dict]:
    """One row per weight: velocity tuned and optimised cycle, the takt, and the savings of optimisation."""
    rows = []
    scale = np.nanmax(np.r_[st.totals["cycle_time_s"].to_numpy(float), st.totals["takt_s"].to_numpy(float), 0.0])
    for ce, g in st.totals.groupby("c_e", sort=True):
        vt = g[g["method"] == "velocity_tuned"].iloc[0].to_dict()
        op = g[g["method"] == "optimized"].iloc[0].to_dict()
        cur = op.get("currency", "")
        rows.append({
            "station": f'<a href="#{st.anchor}">{esc(st.station)}</a> / {esc(st.scenario)}', "c_e": float(ce),
            "cycle": op["cycle_time_s"], "cycle_vt": vt["cycle_time_s"], "takt": op["takt_s"],
            "margin": op["takt_margin_s"],
            "bar": cycle_bar([("velocity tuned", cycle_parts(vt)), ("optimised", cycle_parts(op))], op["takt_s"], scale, 140),
            "split": " / ".join(num(op[c]) for c in PARTS.values()),
            "saving_s": vt["cycle_time_s"] - op["cycle_time_s"],
            "saving_kwh": 1e3 * (vt["energy_mwh_per_year"] - op["energy_mwh_per_year"]),
            "saving_cost": (f"{vt['energy_cost_per_year'] - op['energy_cost_per_year']:.0f} {cur}"
                            if finite(op["energy_cost_per_year"]) and finite(vt["energy_cost_per_year"]) else ""),
            "saving_co2": vt["co2_t_per_year"] - op["co2_t_per_year"],
            "complete": bool(vt["complete"] and op["complete"]), "wrist": op.get("wrist_criteria", "")})
    return rows


OVERVIEW = [
    Col("Station / scenario", value("station"), raw=True, tip="station (links to its section below) / config scenario"),
    Col("Energy weight c_e", value("c_e"), "g", meaning(STATION, "c_e") + "; objective electrical: c_el [s/J]"),
    Col("Cycle time optimised [s]", value("cycle"), ".2f", "optimised: " + meaning(STATION, "cycle_time_s")),
    Col("Cycle time velocity tuned [s]", value("cycle_vt"), ".2f", "the cycle time with velocity-tuned motions (step ii)"),
    Col("Takt [s]", value("takt"), ".2f", meaning(STATION, "takt_s")),
    Col("Takt margin [s]", value("margin"), signed(".2f"), meaning(STATION, "takt_margin_s"), bad_if_negative("margin")),
    Col("Cycle: velocity tuned / optimised", value("bar"), raw=True,
        tip="travel, approach/depart, process and fixed time stacked; the red line is the takt"),
    Col("Travel / appr.-dep. / process / fixed [s]", value("split"), tip="the optimised cycle's four parts"),
    Col("Saving per cycle [s]", value("saving_s"), ".2f", "velocity-tuned minus optimised cycle time"),
    Col("Energy saving [kWh/year]", value("saving_kwh"), ".1f",
        "velocity-tuned minus optimised electrical energy per year (settings.plant.cycles_per_year)"),
    Col("Cost saving [per year]", value("saving_cost"), tip="its cost at settings.plant.price_per_kwh"),
    Col("CO2 saving [t/year]", value("saving_co2"), ".3f", "its CO2 at settings.plant.co2_kg_per_kwh"),
    declared(STATION, "Complete", "complete", cls=lambda r: "" if r["complete"] else "bad"),
    Col("Wrist criteria", value("wrist"), tip=meaning(STATION, "wrist_criteria")),
]



CELL_COLS = [
    Col("Cell", value("cell")), declared(CELL, "Energy weight c_e", "c_e", "g"),
    declared(CELL, "Robot", "robot"),
    declared(CELL, "Status", "status", cls=lambda r: "" if r["status"] == "ok" else "bad"),
    declared(CELL, "Busy [s]", "busy_s", ".2f"),
    declared(CELL, "Waiting [s]", "wait_s", ".2f"),
    declared(CELL, "Waits", "waits"),
    declared(CELL, "Finish [s]", "finish_s", ".2f"),
    declared(CELL, "Cycle time [s]", "cycle_time_s", ".2f"),
    declared(CELL, "Takt [s]", "takt_s", ".2f"),
    declared(CELL, "Takt margin [s]", "takt_margin_s", signed(".2f"),
        bad_if_negative("takt_margin_s")),
    Col("Closest robots [mm]", in_mm("min_clearance_m"), ".1f", meaning(CELL, "min_clearance_m")),
    declared(CELL, "Meetings", "meetings"),
    declared(CELL, "Meet without waits", "uncoordinated_meet"),
    declared(CELL, "Schedule", "schedule_status"),
    declared(CELL, "Reason", "reason", cls=lambda r: "w"),
]


# -- a station's section ---------------------------------------------------------------------------------
def segment_rows(st: StationReview, c_e: float, page_path: str) -> list[dict]:
    """One row per segment at one weight: the optimised motion beside the velocity-tuned one, ranked by
    the optimised travel time (the velocity-tuned one where optimisation left none), longest first."""
    g = st.segments[np.isclose(st.segments["c_e"].to_numpy(float), c_e, rtol=1e-12, atol=0)]
    vt = g[g["method"] == "velocity_tuned"].set_index("segment")
    op = g[g["method"] == "optimized"].set_index("segment")
    energy = objective_energy(st.objective)
    files = st.files(c_e)
    rows = []
    for k in vt.index:
        a, b = vt.loc[k].to_dict(), (op.loc[k].to_dict() if k in op.index else {})
        used = b if b and finite(b.get("travel_time_s")) else a
        seg = f"seg{int(k):02d}"
        fig = files.get("segments")
        play = files.get("playback")
        rows.append({
            "segment": seg, "start": a["start"], "end": a["end"], "time": used["travel_time_s"],
            "time_vt": a["travel_time_s"], "change": 100 * (used["travel_time_s"] / a["travel_time_s"] - 1)
            if finite(a["travel_time_s"]) and a["travel_time_s"] > 0 else np.nan,
            "energy": used["energy_nm2s"], "electrical": used["electrical_energy_j"],
            "energy_change": 100 * (used[energy] / a[energy] - 1) if finite(a[energy]) and a[energy] > 0 else np.nan,
            "clearance": used["min_clearance_m"], "d_c": st.clearance_m, "torque": used["peak_torque_ratio"],
            "rate": used["peak_torque_rate_ratio"], "status": b.get("status", "") or a["status"],
            "valid": bool(b.get("valid", a["valid"])), "reason": b.get("reason", "") or a.get("reason", ""),
            "figure": link(relative(f"{fig}/{seg}.png", page_path), "joints") if fig else "",
            "playback": link(relative(play, page_path), "3D") if play else ""})
    rows.sort(key=lambda r: -r["time"] if finite(r["time"]) else np.inf)
    for i, r in enumerate(rows):
        r["rank"] = i + 1
    return rows


# shown where a weight of the station has a playback page (``StationReview.weights``)
PLAYBACK = Col("3D playback", value("playback"), raw=True, tip="the station's motion at this weight in 3D")
SEGMENT_COLS = [
    Col("Rank", value("rank"), tip="by travel time, longest first (click a header to sort by it)"),
    Col("Segment", value("segment")), Col("From", value("start")), Col("To", value("end")),
    Col("Travel time optimised [s]", value("time"), ".3f", "optimised (the velocity-tuned one where it fell back or failed)"),
    Col("Travel time velocity tuned [s]", value("time_vt"), ".3f", "step (ii) alone"),
    Col("Time change [%]", value("change"), signed(".1f"), "optimised against velocity tuned"),
    Col("Energy ∫uᵀu dt [N²m²s]", value("energy"), ".3g", meaning(SEGMENTS, "energy_nm2s")),
    Col("Electrical energy [J]", value("electrical"), ".0f", meaning(SEGMENTS, "electrical_energy_j")),
    Col("Energy change [%]", value("energy_change"), signed(".1f"),
        "optimised against velocity tuned, in the energy the objective weighs"),
    Col("Smallest clearance [mm]", in_mm("clearance"), ".1f", meaning(SEGMENTS, "min_clearance_m"),
        lambda r: "bad" if finite(r["clearance"]) and r["clearance"] < r["d_c"] else ""),
    Col("d_c [mm]", in_mm("d_c"), ".1f", "the clearance the motion must keep (settings.clearance_m)"),
    Col("Peak torque / limit", value("torque"), ".3f", meaning(SEGMENTS, "peak_torque_ratio"),
        lambda r: "bad" if finite(r["torque"]) and r["torque"] > 1 + 1e-6 else ""),
    Col("Peak torque rate / limit", value("rate"), ".3f", meaning(SEGMENTS, "peak_torque_rate_ratio")),
    declared(SEGMENTS, "Solver status", "status",
        cls=lambda r: "" if r["valid"] and r["status"] != "fallback" else "bad"),
    Col("Joint plot", value("figure"), raw=True, tip="positions, velocities and torques of the segment"),
    PLAYBACK,
]

CYCLE_COLS = [
    declared(STATION, "Energy weight c_e", "c_e", "g"),
    Col("Method", lambda r: r["method"].replace("_", " ")),
    declared(STATION, "Complete", "complete", cls=lambda r: "" if r["complete"] else "bad"),
    declared(STATION, "Cycle time [s]", "cycle_time_s", ".2f"),
    declared(STATION, "Travel [s]", "cycle_travel_time_s", ".2f"),
    declared(STATION, "Approach/depart [s]", "approach_depart_time_s", ".2f"),
    declared(STATION, "Process [s]", "process_time_s", ".2f"),
    declared(STATION, "Fixed [s]", "fixed_time_s", ".2f"),
    declared(STATION, "Takt margin [s]", "takt_margin_s", signed(".2f"),
        bad_if_negative("takt_margin_s")),
    declared(STATION, "Energy ∫uᵀu dt [N²m²s]", "energy_nm2s", ".3g"),
    declared(STATION, "Electrical energy [kJ]", "electrical_energy_kj", ".2f"),
    declared(STATION, "Energy per year [MWh/year]", "energy_mwh_per_year", ".3f"),
    Col("Travel time change [%]", value("travel_time_change_pct"), signed(".1f"),
        meaning(STATION, "travel_time_change_pct")),
    declared(STATION, "Energy change [%]", "energy_change_pct", signed(".1f")),
    Col("Electrical energy change [%]", value("electrical_energy_change_pct"), signed(".1f"),
        meaning(STATION, "electrical_energy_change_pct")),
    declared(STATION, "Failed segments", "failed"),
    declared(STATION, "Fallbacks", "fallbacks"),
]

MOVE_COLS = [
    Col("Weld", value("weld")), declared(MOVES, "Move", "move"),
    declared(MOVES, "Status", "status", cls=lambda r: "" if r["status"] == "ok" else "bad"),
    Col("Distance [mm]", in_mm("distance_m"), ".1f", meaning(MOVES, "distance_m")),
    declared(MOVES, "Travel time [s]", "travel_time_s", ".3f"),
    Col("Smallest clearance [mm]", in_mm("min_clearance_m"), ".1f", meaning(MOVES, "min_clearance_m")),
    Col("In the exempt stretch [mm]", in_mm("min_clearance_exempt_m"), ".1f", meaning(MOVES, "min_clearance_exempt_m")),
    Col("Line deviation [mm]", in_mm("line_deviation_m"), ".2f", meaning(MOVES, "line_deviation_m")),
    Col("Orientation deviation [deg]", lambda r: np.degrees(r["line_rotation_rad"]), ".2f",
        meaning(MOVES, "line_rotation_rad")),
    declared(MOVES, "Peak torque / limit", "peak_torque_ratio", ".2f"),
    declared(MOVES, "Peak torque rate / limit", "peak_torque_rate_ratio", ".2f"),
    declared(MOVES, "Solver status", "solver_status"),
    declared(MOVES, "Touched bodies", "touched"),
    declared(MOVES, "Reason", "reason", cls=lambda r: "w"),
]


FORMATS = {"rapid": "ABB RAPID", "urscript": "URScript", "ros2": "ROS 2"}
PROGRAM_COLS = [
    declared(REPLAY, "Energy weight c_e", "c_e", "g"),
    Col("Format", lambda r: FORMATS.get(r["format"], r["format"]), tip=meaning(REPLAY, "format")),
    Col("Piece", lambda r: "whole cycle" if r["piece"] < 0 else f"{r['segment']} {r['kind']} {r['label']}",
        tip="the piece of the cycle (its segment, kind and move), or the whole cycle"),
    declared(REPLAY, "Status", "status", cls=lambda r: "" if r["status"] == "ok" else "bad"),
    declared(REPLAY, "Planned [s]", "planned_s", ".3f"),
    declared(REPLAY, "Replayed [s]", "replayed_s", ".3f"),
    Col("Added [s]", lambda r: r["replayed_s"] - r["planned_s"], signed(".3f"),
        "the cycle time the program adds to the plan (RAPID: its slowed pieces)"),
    declared(REPLAY, "Stretch", "stretch", ".4f"),
    declared(REPLAY, "Targets", "targets"),
    Col("Move [ms]", lambda r: 1e3 * r["move_s"] if finite(r.get("move_s")) else np.nan, ".1f",
        meaning(REPLAY, "move_s")),
    declared(REPLAY, "Deviation [rad]", "deviation_rad", ".2e"),
    declared(REPLAY, "Tolerance [rad]", "tolerance_rad", ".2e"),
    declared(REPLAY, "Joint", "deviation_joint"),
    Col("TCP deviation [mm]", in_mm("tcp_deviation_m"), ".2f", meaning(REPLAY, "tcp_deviation_m")),
    Col("Smallest clearance [mm]", in_mm("min_clearance_m"), ".2f", meaning(REPLAY, "min_clearance_m")),
    declared(REPLAY, "Velocity / limit", "velocity_ratio", ".3f"),
    declared(REPLAY, "Torque / limit", "torque_ratio", ".3f"),
    declared(REPLAY, "Torque rate / limit", "torque_rate_ratio", ".3f"),
    declared(REPLAY, "Reason", "reason", cls=lambda r: "w"),
]


def program_rows(st: StationReview) -> list[dict]:
    """The robot programs' rows the page shows: each format's whole cycle per weight, then every refused
    piece and every piece RAPID slowed (program/ce<c_e>/replay.parquet has every piece)."""
    if st.programs is None or not len(st.programs):
        return []
    df = st.programs
    stretch = df["stretch"] if "stretch" in df else pd.Series(1.0, index=df.index)
    keep = (df["piece"] < 0) | (df["status"] != "ok") | (stretch.fillna(1.0) > 1.0)
    df = df[keep].assign(cycle=df["piece"] >= 0)
    return df.sort_values(["c_e", "format", "cycle", "piece"], kind="stable").drop(columns="cycle").to_dict("records")


def report_tip(report: str) -> str:
    return f"written after the run by snakemake --report {report} (the make targets do)"


def _links(st: StationReview, page_path: str, report: str) -> str:
    items = []
    for key, text in (("station_html", "all columns (station.html)"), ("comparison", "Table II (comparison.txt)"),
                      ("cspace", "configuration space"), ("rate_limit", "torques with and without the rate limit"),
                      ("takt", "energy at takt (takt.txt)"), ("takt_export", "motion at the allocation (MCAP)"),
                      ("takt_playback", "3D playback at the allocation"),
                      ("takt_program", "robot programs at the allocation (replay.txt)")):
        if st.links.get(key):
            items.append(link(relative(st.links[key], page_path), text))
    for w in st.weights:
        ce = f"{w['c_e']:g}"
        if w.get("tcp"):
            items.append(link(relative(w["tcp"], page_path), f"TCP trace c_e={ce}"))
        if w.get("export"):
            items.append(link(relative(w["export"], page_path), f"motion (MCAP) c_e={ce}"))
    if report:
        items.append(link(relative(report, page_path), "Snakemake report", report_tip(report)))
    return '<p class="links">' + " ".join(items) + "</p>"


def station_section(st: StationReview, page_path: str, report: str) -> str:
    parts = [f'<h2 id="{st.anchor}">{esc(st.title)}</h2>',
             f"<p>{esc(st.description)}</p>" if st.description else "",
             f'<p class="meta">Dynamics: {esc(st.dynamics or "(not recorded)")}; d_c = {num(1e3 * st.clearance_m, ".1f")} mm; '
             f"objective {esc(st.objective)}</p>", _links(st, page_path, report)]
    note = tradeoff_text(tradeoff(st.pareto, energy=objective_energy(st.objective))) if len(st.pareto) else ""
    parts.append('<div class="row"><div>' + figure(st.pareto_png, f"Pareto front of {st.title}", 640)
                 + f"<p class='meta'>{esc(note)}</p></div><div>"
                 + table(st.totals.to_dict("records"), CYCLE_COLS, "The cycle per weight and method")
                 + "</div></div>")
    for i, w in enumerate(sorted(st.totals["c_e"].unique())):
        rows = segment_rows(st, float(w), page_path)
        cols = SEGMENT_COLS if any(r["playback"] for r in rows) else [c for c in SEGMENT_COLS if c is not PLAYBACK]
        parts.append(f"<details{' open' if i == 0 else ''}><summary>Segments at c_e = {w:g}, ranked by travel "
                     f"time ({len(rows)})</summary>"
                     + table(rows, cols, ident=f"{st.anchor}-ce{w:g}", sortable=True,
                             bad=lambda r: not r["valid"]) + "</details>")
    if len(st.moves):
        parts.append(f"<details><summary>Approach and depart moves at the welds ({len(st.moves)}, "
                     f"{num(st.moves.loc[st.moves['status'].eq('ok'), 'travel_time_s'].sum())} s per cycle)</summary>"
                     + table(st.moves.to_dict("records"), MOVE_COLS, sortable=True,
                             bad=lambda r: r["status"] != "ok") + "</details>")
    rows = program_rows(st)
    if rows:
        n = [r for r in rows if r["piece"] < 0]
        ok = sum(r["status"] == "ok" for r in n)
        parts.append(f"<details><summary>Robot programs: {ok} of {len(n)} whole-cycle programs accepted "
                     f"(each written, read back, replayed by its controller model and checked; refused and slowed "
                     f"pieces below their cycle)</summary>"
                     + table(rows, PROGRAM_COLS, ident=f"{st.anchor}-programs", sortable=True,
                             bad=lambda r: r["status"] != "ok") + "</details>")
    return "\n".join(p for p in parts if p)


def _dynamics(stations: list[StationReview]) -> str:
    by: dict[str, list[str]] = {}
    for st in stations:
        by.setdefault(st.dynamics or "(not recorded)", []).append(st.title)
    return "; ".join(f"{esc(d)} ({esc(', '.join(names))})" for d, names in by.items())


def review_page(stations: list[StationReview], lines: list[LineReview] = (), cells: list[CellReview] = (),
                page_path: str = "results/review.html", report: str = "", summary: str = "",
                comparisons: list[tuple[str, str]] = ()) -> str:
    """The run's review page; ``page_path``: where it is written (links are relative to it); ``report``,
    ``summary``: the Snakemake report and the summary table; ``comparisons``: (title, page) of each."""
    links = [link(relative(report, page_path), "Snakemake report", report_tip(report)) if report else "",
             link(relative(summary, page_path), "summary over the stations") if summary else ""]
    links += [link(relative(path, page_path), f"comparison {t}") for t, path in comparisons]
    what = [f"{len(stations)} station run{'s' if len(stations) != 1 else ''}"]
    what += [f"{len(lines)} line{'s' if len(lines) != 1 else ''}"] if lines else []
    what += [f"{len(cells)} cell{'s' if len(cells) != 1 else ''}"] if cells else []
    body = [f"<h1>ecomotion review: {esc(', '.join(what))}</h1>",
            f'<p class="meta">Dynamics: {_dynamics(stations)}</p>',
            '<p class="links">' + " ".join(x for x in links if x) + "</p>",
            "<h2>Stations: cycle time against the takt, and what optimisation saves against velocity tuning</h2>",
            legend(),
            table([r for st in stations for r in overview_rows(st)], OVERVIEW, ident="stations",
                  bad=lambda r: not r["complete"])]
    body += line_tables(lines)
    if cells:
        body += ["<h2>Cells: robots coordinated in time</h2>",
                 table([{**r, "cell": f"{c.cell} / {c.scenario}"} for c in cells for r in c.table.to_dict("records")],
                       CELL_COLS, ident="cells", bad=lambda r: r["status"] not in ("ok",))]
    body += line_figures(lines)
    for c in cells:
        body.append(f"<h2>Cell {esc(c.cell)} / {esc(c.scenario)}</h2>")
        body += [f"<details{' open' if i == 0 else ''}><summary>Gantt chart at c_e = {ce:g}</summary>"
                 + figure(png, f"Gantt chart of {c.cell} at c_e = {ce:g}", 900) + "</details>"
                 for i, (ce, png) in enumerate(sorted(c.gantts.items()))]
    body += [station_section(st, page_path, report) for st in stations]
    return page("ecomotion review", body)
