# Inputs and params of the report rules (report.smk): the trajectories of a station in a fixed
# order, the station spec the figure jobs load, and the final targets. No algorithms here.
from ecomotion.export import SAMPLE_RATE_HZ

METHOD_RULES = {"velocity_tuned": "tune_velocity", "optimized": "solve_ocp"}
REPORT_CATEGORY = "{station} ({scenario})"


def ce_labels(station, scenario):
    return [jobs.ce_label(c) for c in STATIONS[(station, scenario)].settings.weights]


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
                                                        segment=f"seg{k:02d}", ce=jobs.ce_label(c))
            for m, k, c in trajectory_keys(wc)]


def cycle_files(method):
    """The trajectories of one method for every segment at the job's c_e, in cycle order."""
    return lambda wc: expand(PATHS[METHOD_RULES[method]]["trajectory"], station=wc.station, scenario=wc.scenario,
                             segment=segment_ids(wc.station, wc.scenario), ce=wc.ce)


def station_spec(wc):
    st = station_of(wc)
    return {"file": st.file, "overrides": config["scenarios"][wc.scenario], "geometry": st.geometry_digest}


def segment_names(wc):
    return [(sg.start_name, sg.end_name) for sg in SEGMENTS[(wc.station, wc.scenario)]]


def motors_of(wc):
    m = station_of(wc).robot.motors
    return m.as_dict() if m is not None else None


def report_targets():
    """Every station's tables, figures and exports, and the summary over all stations."""
    out = [PATHS["summarize_stations"]["table"]]
    for st, sc in STATIONS:
        wc = {"station": st, "scenario": sc}
        out += [PATHS["report_station"]["comparison"].format(**wc), PATHS["plot_pareto"]["png"].format(**wc)]
        for ce in ce_labels(st, sc):
            out += [PATHS[r][k].format(ce=ce, **wc) for r, k in
                    (("plot_segments", "figures"), ("plot_tcp", "png"), ("export_trajectory", "mcap"))]
        if STATIONS[(st, sc)].robot.nq == 2:
            out.append(PATHS["plot_cspace"]["png"].format(**wc))
    return out
