# Inputs and params of the cell rules (cell.smk): a station with several robots, each run as the station
# <station>.<robot>; its robots' files in the file's robot order. No algorithms here.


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
                        "station": job_params.station_part(p) | {"process": dict(p.settings["process"])}}
                       for p in ps],
            "clearance_m": float(s["clearance_m"]), "fixed_time_s": float(s["process"]["fixed_time_s"]),
            "takt_s": s["process"]["takt_s"],
            "coordination": {"resolution_s": float(c.get("resolution_s", 0.01)),
                             "time_limit_s": float(c.get("time_limit_s", 60.0))}}


def cell_trajectory_keys(wc):
    """Per robot (in the file's robot order) the (method, segment, c_e) of its trajectories, its time-constrained
    ones included (takt_trajectory_keys)."""
    return [takt_trajectory_keys(wc_of({"station": s, "scenario": wc.scenario})) for s in cell_robots_of(wc)]


def cell_trajectory_files(wc):
    """Every trajectory of every robot, robot after robot, in the order of cell_trajectory_keys."""
    return [f for s in cell_robots_of(wc)
            for f in takt_trajectory_files(wc_of({"station": s, "scenario": wc.scenario}))]


def cell_takt_points(wc):
    """Every robot's time-constrained points (the checkpoints takt_gaps), when config takt_refine is on."""
    return [f for s in cell_robots_of(wc) for f in takt_points_files(wc_of({"station": s, "scenario": wc.scenario}))]


def cell_takt(wc):
    """The takt of a cell at takt (coordinate_takt): config takt_targets of the cell, else settings.process.takt_s."""
    target = (config.get("takt_targets") or {}).get(wc.cell)
    if target is not None:
        return float(target)
    t = cell_prepared(wc)[0].settings["process"].get("takt_s")
    return None if t is None else float(t)


def cell_ce_labels(cell, scenario):
    return ce_labels(CELLS[(cell, scenario)][0], scenario)


def cell_targets():
    """Every cell's coordination at every weight and its tables."""
    out = []
    for (cell, sc) in CELLS:
        out += [PATHS["report_cell"]["text"].format(cell=cell, scenario=sc)]
        for ce in cell_ce_labels(cell, sc):
            out += [PATHS["coordinate_cell"][k].format(cell=cell, scenario=sc, ce=ce) for k in ("png", "mcap")]
            out += [PATHS["playback_cell"][k].format(cell=cell, scenario=sc, ce=ce) for k in ("html", "mcap")]
        if cell_takt(SimpleNamespace(cell=cell, scenario=sc)) is not None:
            out.append(PATHS["coordinate_takt"]["takt"].format(cell=cell, scenario=sc))
    return out
