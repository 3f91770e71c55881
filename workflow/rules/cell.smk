# Stations with several robots (ecomotion.station.cell): each robot runs as the station <station>.<robot>;
# here its robots are coordinated in time at every weight, and the cell's tables gather theirs.
# No algorithms here: ecomotion.steps.coordinate and ecomotion.coordination.


include: "common_cell.smk"


rule coordinate_cell:
    message:
        "Coordinating the robots of {wildcards.cell}/{wildcards.scenario} at c_e={wildcards.ce}"
    input:
        tuned=cell_cycle_files("velocity_tuned"),
        optimized=cell_cycle_files("optimized"),
        moves=cell_files(PATHS["approach_moves"]["trajectories"]),
    output:
        **{k: v for k, v in layout.outputs("coordinate_cell").items() if k != "png"},
        png=report(PATHS["coordinate_cell"]["png"], caption="../report/gantt.rst", category="{cell} ({scenario})",
                   subcategory="coordination", labels={"figure": "Gantt chart", "c_e": "{ce}"}),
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


rule playback_cell:
    message:
        "3D playback of the cycle of {wildcards.cell}/{wildcards.scenario} at c_e={wildcards.ce} (HTML, MCAP)"
    input:
        tuned=cell_cycle_files("velocity_tuned"),
        optimized=cell_cycle_files("optimized"),
        moves=cell_files(PATHS["approach_moves"]["trajectories"]),
        schedule=PATHS["coordinate_cell"]["schedule"],
    output:
        **layout.outputs("playback_cell"),
    params:
        title=lambda wc: f"{wc.cell}/{wc.scenario}, c_e = {wc.ce}",
        c_e=lambda wc: float(wc.ce),
        fps=PLAYBACK_FPS,
        rate_hz=PLAYBACK_MCAP_HZ,
        visual_meshes=lambda wc: [job_params.visual_meshes(p) for p in cell_prepared(wc)],
        **{k: (lambda wc, k=k: coordinate_params(wc)[k])
           for k in ("robots", "clearance_m", "fixed_time_s", "takt_s", "coordination")},
    log:
        PATHS["playback_cell"]["log"],
    threads: 1
    resources:
        mem_mb=1500,
        runtime=30,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/playback_cell.py"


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


rule coordinate_takt:
    message:
        "The robots of {wildcards.cell}/{wildcards.scenario} at takt: allocated, coordinated and certified"
    input:
        fronts=cell_files(PATHS["report_takt"]["fronts"]),
        stations=cell_files(PATHS["report_station"]["station"]),
        trajectories=cell_trajectory_files,
        points=cell_takt_points,
        moves=cell_files(PATHS["approach_moves"]["trajectories"]),
        cells=lambda wc: [PATHS["coordinate_cell"]["cell"].format(cell=wc.cell, scenario=wc.scenario, ce=ce)
                          for ce in cell_ce_labels(wc.cell, wc.scenario)],
    output:
        **{k: v for k, v in layout.outputs("coordinate_takt").items() if k != "png"},
        png=report(PATHS["coordinate_takt"]["png"], caption="../report/gantt_takt.rst",
                   category="{cell} ({scenario})", subcategory="coordination", labels={"figure": "Gantt chart at takt"}),
    params:
        title=lambda wc: f"{wc.cell}/{wc.scenario}",
        takt=cell_takt,
        trajectory_keys=cell_trajectory_keys,
        **{k: (lambda wc, k=k: coordinate_params(wc)[k]) for k in ("robots", "clearance_m", "fixed_time_s", "coordination")},
    log:
        PATHS["coordinate_takt"]["log"],
    threads: 1
    resources:
        mem_mb=1500,
        runtime=60,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/coordinate_takt.py"
