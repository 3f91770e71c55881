# Stations with several robots (ecomotion.cell): each robot runs as the station <station>.<robot>;
# here its robots are coordinated in time at every weight, and the cell's tables gather theirs.
# No algorithms here: ecomotion.steps.coordinate and ecomotion.coordination.


def cell_robots_of(wc):
    return CELLS[(wc.cell, wc.scenario)]


def cell_prepared(wc):
    return [PREPARED[(s, wc.scenario)] for s in cell_robots_of(wc)]


def cell_files(template):
    """One file per robot of the cell (its station's), in the file's robot order."""
    return lambda wc: [template.format(station=s, scenario=wc.scenario) for s in cell_robots_of(wc)]


def cell_cycle_files(method):
    """Every robot's trajectories of one method at the job's weight, robot after robot, in cycle order."""
    return lambda wc: [f for s in cell_robots_of(wc) for f in
                       expand(PATHS[METHOD_RULES[method]]["trajectory"], station=s, scenario=wc.scenario,
                              segment=segment_ids(s, wc.scenario), ce=wc.ce)]


def coordinate_params(wc):
    ps = cell_prepared(wc)
    s = ps[0].settings
    c = s.get("coordination") or {}
    return {"robots": [{"robot": layout.station_robot(p.name), "segments": len(SEGMENTS[(p.name, wc.scenario)]),
                        "geometry": p.geometry_digest} for p in ps],
            "clearance_m": float(s["clearance_m"]), "fixed_time_s": float(s["process"]["fixed_time_s"]),
            "takt_s": s["process"]["takt_s"],
            "coordination": {"resolution_s": float(c.get("resolution_s", 0.01)),
                             "time_limit_s": float(c.get("time_limit_s", 60.0))}}


def cell_ce_labels(cell, scenario):
    return ce_labels(CELLS[(cell, scenario)][0], scenario)


def cell_targets():
    """Every cell's coordination at every weight and its tables."""
    out = []
    for (cell, sc) in CELLS:
        out += [PATHS["report_cell"]["text"].format(cell=cell, scenario=sc)]
        for ce in cell_ce_labels(cell, sc):
            out += [PATHS["coordinate_cell"][k].format(cell=cell, scenario=sc, ce=ce) for k in ("png", "mcap")]
    return out


rule coordinate_cell:
    message:
        "Coordinating the robots of {wildcards.cell}/{wildcards.scenario} at c_e={wildcards.ce}"
    input:
        stations=cell_files(PATHS["prepare_station"]["station"]),
        tuned=cell_cycle_files("velocity_tuned"),
        optimized=cell_cycle_files("optimized"),
        moves=cell_files(PATHS["approach_moves"]["trajectories"]),
    output:
        **layout.outputs("coordinate_cell"),
    params:
        title=lambda wc: f"{wc.cell}/{wc.scenario}",
        c_e=lambda wc: float(wc.ce),
        rate_hz=SAMPLE_RATE_HZ,
        **{k: (lambda wc, k=k: coordinate_params(wc)[k])
           for k in ("robots", "clearance_m", "fixed_time_s", "takt_s", "coordination")},
    log:
        PATHS["coordinate_cell"]["log"],
    threads: 1
    resources:
        mem_mb=1500,
        runtime=30,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/coordinate_cell.py"


rule report_cell:
    message:
        "Cell tables of {wildcards.cell}/{wildcards.scenario}"
    input:
        cells=lambda wc: [PATHS["coordinate_cell"]["cell"].format(cell=wc.cell, scenario=wc.scenario, ce=ce)
                          for ce in cell_ce_labels(wc.cell, wc.scenario)],
        texts=lambda wc: [PATHS["coordinate_cell"]["text"].format(cell=wc.cell, scenario=wc.scenario, ce=ce)
                          for ce in cell_ce_labels(wc.cell, wc.scenario)],
        stations=cell_files(PATHS["report_station"]["station"]),
        segments=cell_files(PATHS["report_station"]["segments"]),
    output:
        **layout.outputs("report_cell"),
    params:
        title=lambda wc: f"{wc.cell}/{wc.scenario}",
        robots=lambda wc: [layout.station_robot(s) for s in cell_robots_of(wc)],
    log:
        PATHS["report_cell"]["log"],
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/report_cell.py"
