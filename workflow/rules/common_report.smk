# Inputs and params of the report rules (report.smk): the trajectories of a station in a fixed
# order, what the figure jobs take from the prepared station, and the final targets. No algorithms here.
import json
from types import SimpleNamespace

from ecomotion.export.rates import FPS as PLAYBACK_FPS, SAMPLE_RATE_HZ
from ecomotion.export.formats import formats_for

PLAYBACK_MCAP_HZ = 50.0  # the 3D MCAP's samples (the link transforms of every robot)

METHOD_RULES = {"velocity_tuned": "tune_velocity", "optimized": "solve_ocp"}
REPORT_CATEGORY = "{station} ({scenario})"


def ce_subcategory(wc):
    """The report's subcategory of a per-weight result, numbered so that the weights sort in their order."""
    ces = ce_labels(wc.station, wc.scenario)
    return f"weight {ces.index(wc.ce) + 1}/{len(ces)}: c_e = {wc.ce}"


def trajectory_keys(wc):
    """(method, segment, c_e) of every trajectory of a station, in the order of trajectory_files."""
    return [(m, sg.index, float(ce)) for m in METHOD_RULES for sg in SEGMENTS[(wc.station, wc.scenario)]
            for ce in ce_labels(wc.station, wc.scenario)]


def trajectory_files(wc):
    return [PATHS[METHOD_RULES[m]]["trajectory"].format(station=wc.station, scenario=wc.scenario,
                                                        segment=f"seg{k:02d}", ce=layout.ce_label(c))
            for m, k, c in trajectory_keys(wc)]


def cycle_files(method):
    """The trajectories of one method for every segment at the job's c_e, in cycle order."""
    return lambda wc: expand(PATHS[METHOD_RULES[method]]["trajectory"], station=wc.station, scenario=wc.scenario,
                             segment=segment_ids(wc.station, wc.scenario), ce=wc.ce)


def wc_of(d):
    """A dict of wildcards as the wildcards object the input and params functions get."""
    return SimpleNamespace(**d)


def station_takt(wc):
    """The takt a station's allocation is held to (report_takt): config takt_targets, else settings.process.takt_s."""
    target = (config.get("takt_targets") or {}).get(wc.station)
    if target is not None:
        return {"takt_s": float(target), "source": "config takt_targets"}
    t = (prepared_of(wc).settings.get("process") or {}).get("takt_s")
    return {"takt_s": None if t is None else float(t), "source": "settings.process.takt_s" if t is not None else "none"}


def takt_refine():
    """config takt_refine: the time-constrained solves where the fronts are too coarse (max_points 0 and no
    slow_end: none)."""
    r = config.get("takt_refine") or {}
    return {"gap_s": float(r.get("gap_s", 0.1)), "max_points": int(r.get("max_points", 0)),
            "slow_end": bool(r.get("slow_end", False))}


def takt_refine_on():
    r = takt_refine()
    return r["max_points"] > 0 or r["slow_end"]


def takt_points_files(wc):
    """[the station's points to solve (the checkpoint takt_gaps)], or none when takt_refine is off."""
    return [PATHS["takt_gaps"]["points"].format(station=wc.station, scenario=wc.scenario)] \
        if takt_refine_on() else []


def takt_points_table(wc):
    """[every time-constrained solve's row (collect_takt_points)], or none when takt_refine is off. A plain
    input of report_takt, not one through the checkpoint: Snakemake does not look at a job whose input
    waits for a checkpoint that has not run (a second pass does, once it ran), so report_takt reruns when
    takt_refine is switched on only because its input files change."""
    return [PATHS["collect_takt_points"]["table"].format(station=wc.station, scenario=wc.scenario)] \
        if takt_refine_on() else []


def takt_points(wc):
    """The station's time-constrained points (ecomotion.report.takt_points.refine_points), once known."""
    if not takt_refine_on():
        return []
    f = checkpoints.takt_gaps.get(station=wc.station, scenario=wc.scenario).output.points
    return json.loads(Path(f).read_text())["points"]


def takt_point_of(wc):
    """The point of a solve_takt_point job (its segment and bound label)."""
    k = int(wc.segment[3:])
    for p in takt_points(wc):
        if p["segment"] == k and p["label"] == wc.tb:
            return p
    raise ValueError(f"{wc.station}/{wc.scenario}: no time-constrained point {wc.segment} within {wc.tb} s "
                     f"in {PATHS['takt_gaps']['points'].format(station=wc.station, scenario=wc.scenario)}")


def takt_point_start(wc):
    """A time-constrained solve's start: the trajectory of its gap's faster neighbour."""
    p = takt_point_of(wc)
    return PATHS[METHOD_RULES[p["start_method"]]]["trajectory"].format(
        station=wc.station, scenario=wc.scenario, segment=wc.segment, ce=layout.ce_label(p["start_c_e"]))


def takt_point_params(wc):
    return job_params.takt_point_params(prepared_of(wc), segment_of(wc), takt_point_of(wc))


def takt_point_files(key):
    """The outputs ``key`` of every time-constrained solve of a station, in the order of takt_points."""
    return lambda wc: [PATHS["solve_takt_point"][key].format(station=wc.station, scenario=wc.scenario,
                                                             segment=f"seg{p['segment']:02d}", tb=p["label"])
                       for p in takt_points(wc)]


def takt_trajectory_keys(wc):
    """trajectory_keys and the time-constrained motions' (time_bounded, segment, bound) (report.takt.motion_key)."""
    return trajectory_keys(wc) + [("time_bounded", p["segment"], p["time_bound_s"]) for p in takt_points(wc)]


def takt_trajectory_files(wc):
    return trajectory_files(wc) + takt_point_files("trajectory")(wc)


def station_part(wc):
    """What a figure or export job reads of the station (ecomotion.jobs.params.station_part): it reruns when the
    robot, tool, cell, welds or the settings it uses change (its other inputs are trajectories)."""
    return job_params.station_part(prepared_of(wc))


def segment_names(wc):
    """The segments' (start, end) names; none for a sequenced station (its job reads them from the order)."""
    if sequenced(wc.station, wc.scenario):
        return []
    return [(sg.start_name, sg.end_name) for sg in SEGMENTS[(wc.station, wc.scenario)]]


def figure_threads(wc):
    """plot_segments: two drawing processes from 8 segments on (a figure takes about 1.2 s), else one:
    for a few figures both cores are not worth holding (and a small SLURM node waits for them)."""
    return 2 if len(SEGMENTS[(wc.station, wc.scenario)]) >= 8 else 1


def program_station(wc):
    """What export_program reads of the station: the part the figures read, and the process times (the
    welds' dwells are part of the program)."""
    p = prepared_of(wc)
    return job_params.station_part(p) | {"process": dict(p.settings["process"])}


def program_params(wc):
    """The formats the robot has, what RAPID needs of the robot (locked joints, the tool's load) and the
    config's program section (rates, periods, tolerances)."""
    p = prepared_of(wc)
    robot, tool = p.definition.get("robot", {}), p.definition.get("tool", {})
    return {"formats": formats_for(robot.get("model"), p.joint_names),
            "locked_deg": {k: float(v) for k, v in (robot.get("locked_joints_deg") or {}).items()},
            "tool": {k: tool[k] for k in ("mass_kg", "com", "inertia_kgm2") if k in tool},
            "program": config["program"]}


def program_schedule(wc):
    """A cell's robot: the cell's schedule at the job's weight (its blocks' starts, the waits); else nothing."""
    robot = layout.station_robot(wc.station)
    if not robot:
        return []
    return [PATHS["coordinate_cell"]["schedule"].format(cell=wc.station.split(".")[0], scenario=wc.scenario,
                                                         ce=wc.ce)]


def program_files(wc):
    """The replay tables of every weight of a station (its review HTML shows them)."""
    return [PATHS["export_program"]["replay"].format(station=wc.station, scenario=wc.scenario, ce=ce)
            for ce in ce_labels(wc.station, wc.scenario)]


def takt_exports(wc):
    """What a station with a takt exports of its allocation, by review link name: the cycle's MCAP, and (not a
    cell's robot, whose cycle is the cell's: coordinate_takt) its robot programs and playback; none without a
    takt."""
    if not station_takt(wc_of(wc))["takt_s"]:
        return {}
    out = {"takt_export": PATHS["export_takt"]["mcap"].format(**wc)}
    if not layout.station_robot(wc["station"]):
        out |= {"takt_program": PATHS["program_takt"]["text"].format(**wc),
                "takt_playback": PATHS["playback_takt"]["html"].format(**wc)}
    return out


def report_targets():
    """Every station's tables, figures and exports, and the summary over all stations."""
    out = [PATHS["summarize_stations"]["table"]]
    for station, scenario in STATIONS:
        wc = {"station": station, "scenario": scenario}
        out += [PATHS["report_station"]["comparison"].format(**wc), PATHS["page_station"]["html"].format(**wc),
                PATHS["plot_pareto"]["png"].format(**wc),
                PATHS["report_takt"]["table"].format(**wc),
                *takt_exports(wc).values(),
                PATHS["prepare_station"]["station"].format(**wc)]
        for ce in ce_labels(station, scenario):
            out += [PATHS[r][k].format(ce=ce, **wc) for r, k in
                    (("plot_segments", "figures"), ("plot_tcp", "png"), ("export_trajectory", "mcap"),
                     ("export_program", "replay"))]
            if not layout.station_robot(station):  # a cell's robots play in the cell's page
                out += [PATHS["playback_station"][k].format(ce=ce, **wc) for k in ("html", "mcap")]
        if PREPARED[(station, scenario)].nq == 2:
            out.append(PATHS["plot_cspace"]["png"].format(**wc))
        if tracking_on(station, scenario):
            out += [PATHS["report_tracking"][k].format(**wc) for k in ("table", "png")]
        if RATE_FIGURE and (station, scenario) == (RATE_FIGURE["station"], RATE_FIGURE["scenario"]):
            out.append(PATHS["plot_rate_limit"]["png"].format(**wc))
    return out


def playback_part(wc):
    """What the playback reads of the station: its part (station_part) and the welds' process times."""
    p = prepared_of(wc)
    return job_params.station_part(p) | {"process": dict(p.settings["process"])}


def playback_page(station, scenario, ce):
    """The playback page of a station at a weight: a cell's robot's is its cell's page."""
    robot = layout.station_robot(station)
    if robot:
        return PATHS["playback_cell"]["html"].format(cell=station.split(".")[0], scenario=scenario, ce=ce)
    return PATHS["playback_station"]["html"].format(station=station, scenario=scenario, ce=ce)


def cell_playback_targets():
    """Every cell's playback page and MCAP at every weight."""
    return [PATHS["playback_cell"][k].format(cell=c, scenario=sc, ce=ce) for (c, sc) in CELLS
            for ce in ce_labels(CELLS[(c, sc)][0], sc) for k in ("html", "mcap")]


# -- tracking (track.smk)
def tracking_on(station, scenario):
    """settings.tracking.enabled of a station (on by default)."""
    return bool((PREPARED[(station, scenario)].settings.get("tracking") or {}).get("enabled", True))


def tracking_tables(wc):
    return expand(PATHS["track_trajectory"]["table"], station=wc.station, scenario=wc.scenario,
                  ce=ce_labels(wc.station, wc.scenario))


def rate_figure_trajectory(wc, scenario):
    """The optimised trajectory of the rate figure's segment and weight in one scenario (config rate_figure)."""
    rf = RATE_FIGURE
    if rf["segment"] not in segment_ids(wc.station, scenario):
        raise ValueError(f"config: rate_figure.segment: {wc.station} has no segment {rf['segment']}")
    return PATHS["solve_ocp"]["trajectory"].format(station=wc.station, scenario=scenario, segment=rf["segment"],
                                                   ce=layout.ce_label(rf["ce"]))


# -- lines (line.smk)
def line_station_tables(wc):
    return [PATHS["report_station"]["station"].format(station=s.station, scenario=s.scenario)
            for s in LINES[wc.line].stations]


def line_station_fronts(wc):
    """Each station's takt fronts (report_takt), in the order of line_station_tables."""
    return [PATHS["report_takt"]["fronts"].format(station=s.station, scenario=s.scenario)
            for s in LINES[wc.line].stations]


def line_record(wc):
    ln = LINES[wc.line]
    return {"name": ln.name, "file": ln.file, "takt_s": ln.takt_s, "cycles_per_year": ln.cycles_per_year,
            "stations": [[s.station, s.scenario] for s in ln.stations]}


# -- the review page (review_run) and the comparisons (compare_scenarios)
def review_station(station, scenario):
    """What the review page shows of a station besides its tables: its settings and where its files are."""
    p = PREPARED[(station, scenario)]
    wc = {"station": station, "scenario": scenario}
    rate = RATE_FIGURE and (station, scenario) == (RATE_FIGURE["station"], RATE_FIGURE["scenario"])
    return {"station": station, "scenario": scenario, "description": p.description,
            "dynamics": p.settings["dynamics"], "clearance_m": float(p.settings["clearance_m"]),
            "objective": p.settings["objective"],
            "links": {"station_html": PATHS["page_station"]["html"].format(**wc),
                      "comparison": PATHS["report_station"]["comparison"].format(**wc),
                      "cspace": PATHS["plot_cspace"]["png"].format(**wc) if p.nq == 2 else "",
                      "rate_limit": PATHS["plot_rate_limit"]["png"].format(**wc) if rate else "",
                      "takt": PATHS["report_takt"]["text"].format(**wc), **takt_exports(wc)},
            "weights": [{"c_e": c, "segments": PATHS["plot_segments"]["figures"].format(ce=layout.ce_label(c), **wc),
                         "tcp": PATHS["plot_tcp"]["png"].format(ce=layout.ce_label(c), **wc),
                         "export": PATHS["export_trajectory"]["mcap"].format(ce=layout.ce_label(c), **wc),
                         "playback": playback_page(station, scenario, layout.ce_label(c))}
                        for c in p.weights]}


def review_log():
    """The review page's log, named after the page (results/lines/review.html: review_run_lines_review.log)."""
    page = "_".join(Path(config["review_page"]).with_suffix("").parts[1:])
    return PATHS["review_run"]["log"].format(page=page)


def station_files(rule, key):
    return [PATHS[rule][key].format(station=s, scenario=sc) for s, sc in STATIONS]


def review_cells():
    """Every cell of the run with its weights, in the order of the Gantt charts of review_run's input."""
    return [{"cell": c, "scenario": sc, "weights": list(PREPARED[(robots[0], sc)].weights)}
            for (c, sc), robots in CELLS.items()]


def comparison_file(key, station, a, b):
    return PATHS["compare_scenarios"][key].format(station=station, scenario_a=a, scenario_b=b)


def compared(side, rule, key):
    """A file of scenario A or B of the compared station (rule compare_scenarios)."""
    return lambda wc: PATHS[rule][key].format(station=wc.station, scenario=getattr(wc, f"scenario_{side}"))


def compare_targets():
    return [comparison_file(k, *c) for c in COMPARE for k in ("table", "inputs", "html")]
