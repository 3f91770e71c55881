# Station reports: tables, the Table II comparison, figures, the trajectory export, the
# cross-station summary, two scenarios compared and the review page of the run (config review_page); the
# figures and HTML tables are flagged for `snakemake --report`.


include: "common_report.smk"


rule report_station:
    message:
        "Station tables of {wildcards.station}/{wildcards.scenario}"
    input:
        plans=PATHS["collect_plans"]["table"],
        tuned=PATHS["collect_tuning"]["table"],
        optimized=PATHS["collect_ocp"]["table"],
        moves=PATHS["approach_moves"]["table"],
        trajectories=trajectory_files,
        sequence=order_inputs,
    output:
        segments=PATHS["report_station"]["segments"],
        station=PATHS["report_station"]["station"],
        pareto=PATHS["report_station"]["pareto"],
        comparison=PATHS["report_station"]["comparison"],
    params:
        names=segment_names,
        station=lambda wc: f"{wc.station}/{wc.scenario}",
        motors=lambda wc: prepared_of(wc).motors,
        trajectory_keys=trajectory_keys,
        plant=lambda wc: prepared_of(wc).settings["plant"],
        process=lambda wc: prepared_of(wc).settings.get("process"),
        objective=lambda wc: prepared_of(wc).settings["objective"],
        dynamics=lambda wc: prepared_of(wc).settings["dynamics"],
    log:
        PATHS["report_station"]["log"],
    priority: PRIORITY_CHAIN
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/report_station.py"


# The station's page of every column: the tables above with the robot programs' replays, its own job so
# that the tables, and the takt allocation made from them, need not wait for the programs.


rule page_station:
    message:
        "Station page of {wildcards.station}/{wildcards.scenario}"
    input:
        segments=PATHS["report_station"]["segments"],
        station=PATHS["report_station"]["station"],
        pareto=PATHS["report_station"]["pareto"],
        moves=PATHS["approach_moves"]["table"],
        sequence=order_inputs,
        programs=program_files,
    output:
        html=report(PATHS["page_station"]["html"], caption="../report/station_table.rst",
                    category=REPORT_CATEGORY, subcategory="all weights", labels={"figure": "station tables"}),
    params:
        station=lambda wc: f"{wc.station}/{wc.scenario}",
        description=lambda wc: prepared_of(wc).description,
        dynamics=lambda wc: prepared_of(wc).settings["dynamics"],
    log:
        PATHS["page_station"]["log"],
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/page_station.py"


rule plot_pareto:
    message:
        "Pareto front of {wildcards.station}/{wildcards.scenario}"
    input:
        pareto=PATHS["report_station"]["pareto"],
    output:
        png=report(PATHS["plot_pareto"]["png"], caption="../report/pareto.rst", category=REPORT_CATEGORY,
                   subcategory="all weights", labels={"figure": "Pareto front"}),
        svg=PATHS["plot_pareto"]["svg"],
    params:
        title=lambda wc: f"{wc.station}/{wc.scenario}",
    log:
        PATHS["plot_pareto"]["log"],
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/plot_pareto.py"


rule plot_segments:
    message:
        "Joint plots of every segment of {wildcards.station}/{wildcards.scenario} at c_e={wildcards.ce}"
    input:
        tuned=cycle_files("velocity_tuned"),
        optimized=cycle_files("optimized"),
        sequence=order_inputs,
    output:
        figures=report(directory(PATHS["plot_segments"]["figures"]), patterns=["{segment}.png"],
                       caption="../report/segment.rst", category=REPORT_CATEGORY, subcategory=ce_subcategory,
                       labels={"figure": "joints {segment}"}),
    params:
        station=station_part,
        names=segment_names,
        title=lambda wc: f"{wc.station}/{wc.scenario}",
        c_e=lambda wc: float(wc.ce),
    log:
        PATHS["plot_segments"]["log"],
    priority: PRIORITY_MEDIUM
    threads: figure_threads  # the figures are drawn by this many processes
    resources:
        mem_mb=800,
        runtime=15,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/plot_segments.py"


rule plot_tcp:
    message:
        "TCP trace of {wildcards.station}/{wildcards.scenario} at c_e={wildcards.ce}"
    input:
        tuned=cycle_files("velocity_tuned"),
        optimized=cycle_files("optimized"),
    output:
        png=report(PATHS["plot_tcp"]["png"], caption="../report/tcp.rst", category=REPORT_CATEGORY,
                   subcategory=ce_subcategory, labels={"figure": "TCP trace"}),
        svg=PATHS["plot_tcp"]["svg"],
    params:
        station=station_part,
        title=lambda wc: f"{wc.station}/{wc.scenario}: tool-centre-point trace of the cycle, c_e = {wc.ce}",
    log:
        PATHS["plot_tcp"]["log"],
    threads: 1
    resources:
        mem_mb=800,
        runtime=5,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/plot_tcp.py"


rule plot_cspace:
    message:
        "Configuration-space plot of {wildcards.station}/{wildcards.scenario}"
    input:
        trajectories=trajectory_files,
    output:
        png=report(PATHS["plot_cspace"]["png"], caption="../report/cspace.rst", category=REPORT_CATEGORY,
                   subcategory="all weights", labels={"figure": "configuration space"}),
        svg=PATHS["plot_cspace"]["svg"],
    params:
        station=station_part,
        trajectory_keys=trajectory_keys,
        title=lambda wc: f"{wc.station}/{wc.scenario}: configuration space (paper Fig. 3b)",
    log:
        PATHS["plot_cspace"]["log"],
    threads: 1
    resources:
        mem_mb=800,
        runtime=10,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/plot_cspace.py"


rule plot_rate_limit:
    message:
        "Torques of {wildcards.station}/{wildcards.scenario} with and without the torque-rate limit"
    input:
        with_limit=lambda wc: rate_figure_trajectory(wc, RATE_FIGURE["scenario"]),
        without=lambda wc: rate_figure_trajectory(wc, RATE_FIGURE["without"]),
    output:
        png=report(PATHS["plot_rate_limit"]["png"], caption="../report/rate_limit.rst", category=REPORT_CATEGORY,
                   subcategory="all weights", labels={"figure": "torque-rate limit"}),
        svg=PATHS["plot_rate_limit"]["svg"],
    params:
        station=station_part,
        title=lambda wc: f"{wc.station}/{wc.scenario} {RATE_FIGURE['segment']} at c_e = {RATE_FIGURE['ce']:g}",
    log:
        PATHS["plot_rate_limit"]["log"],
    threads: 1
    resources:
        mem_mb=800,
        runtime=5,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/plot_rate_limit.py"


rule export_trajectory:
    message:
        "Exporting the cycle of {wildcards.station}/{wildcards.scenario} at c_e={wildcards.ce} (MCAP, Parquet)"
    input:
        tuned=cycle_files("velocity_tuned"),
        optimized=cycle_files("optimized"),
    output:
        mcap=PATHS["export_trajectory"]["mcap"],
        samples=PATHS["export_trajectory"]["samples"],
    params:
        station=station_part,
        title=lambda wc: f"{wc.station}/{wc.scenario}",
        c_e=lambda wc: float(wc.ce),
        rate_hz=SAMPLE_RATE_HZ,
    log:
        PATHS["export_trajectory"]["log"],
    threads: 1
    resources:
        mem_mb=800,
        runtime=5,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/export_trajectory.py"


rule playback_station:
    message:
        "3D playback of the cycle of {wildcards.station}/{wildcards.scenario} at c_e={wildcards.ce} (HTML, MCAP)"
    input:
        tuned=cycle_files("velocity_tuned"),
        optimized=cycle_files("optimized"),
        moves=PATHS["approach_moves"]["trajectories"],
    output:
        **layout.outputs("playback_station"),
    params:
        station=playback_part,
        visual_meshes=lambda wc: job_params.visual_meshes(prepared_of(wc)),
        robot=lambda wc: layout.station_robot(wc.station) or "robot",
        title=lambda wc: f"{wc.station}/{wc.scenario}, c_e = {wc.ce}",
        c_e=lambda wc: float(wc.ce),
        fps=PLAYBACK_FPS,
        rate_hz=PLAYBACK_MCAP_HZ,
    log:
        PATHS["playback_station"]["log"],
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/playback_station.py"


rule summarize_stations:
    message:
        "Summary over all stations and scenarios"
    input:
        stations=[PATHS["report_station"]["station"].format(station=s, scenario=sc) for s, sc in STATIONS],
    output:
        table=PATHS["summarize_stations"]["table"],
        html=report(PATHS["summarize_stations"]["html"], caption="../report/summary.rst", category="Summary",
                    labels={"figure": "all stations"}),
    params:
        station_keys=[[s, sc] for s, sc in STATIONS],
    log:
        PATHS["summarize_stations"]["log"],
    threads: 1
    resources:
        mem_mb=300,
        runtime=5,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/summarize_stations.py"


rule compare_scenarios:
    message:
        "Comparing {wildcards.station}: {wildcards.scenario_a} (A) against {wildcards.scenario_b} (B)"
    input:
        a_segments=compared("a", "report_station", "segments"),
        b_segments=compared("b", "report_station", "segments"),
        a_station=compared("a", "report_station", "station"),
        b_station=compared("b", "report_station", "station"),
        a_record=compared("a", "prepare_station", "station"),
        b_record=compared("b", "prepare_station", "station"),
    output:
        **layout.outputs("compare_scenarios"),
    params:
        title=lambda wc: f"{wc.station}: scenario {wc.scenario_a} against {wc.scenario_b}",
        labels=lambda wc: [wc.scenario_a, wc.scenario_b],
    log:
        PATHS["compare_scenarios"]["log"],
    threads: 1
    resources:
        mem_mb=300,
        runtime=5,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/compare_scenarios.py"


rule review_run:
    message:
        f"The review page of the run ({config['review_page']})"
    input:
        stations=station_files("report_station", "station"),
        segments=station_files("report_station", "segments"),
        moves=station_files("approach_moves", "table"),
        pareto=station_files("report_station", "pareto"),
        pareto_png=station_files("plot_pareto", "png"),
        programs=[PATHS["export_program"]["replay"].format(station=s, scenario=sc, ce=layout.ce_label(w))
                  for s, sc in STATIONS for w in PREPARED[(s, sc)].weights],
        lines=[PATHS["report_line"]["table"].format(line=name) for name in LINES],
        takt_png=[PATHS["report_line"]["png"].format(line=name) for name in LINES],
        energy_png=[PATHS["report_line"]["energy_png"].format(line=name) for name in LINES],
        cells=[PATHS["report_cell"]["cell"].format(cell=c, scenario=sc) for c, sc in CELLS],
        gantt=[PATHS["coordinate_cell"]["png"].format(cell=c["cell"], scenario=c["scenario"], ce=layout.ce_label(w))
               for c in review_cells() for w in c["weights"]],
        summary=PATHS["summarize_stations"]["html"],  # linked
        # not read: the files the page links to, so that asking for the page makes them
        linked=report_targets() + compare_targets() + cell_playback_targets(),
    output:
        html=config["review_page"],
    params:
        stations=[review_station(s, sc) for s, sc in STATIONS],
        lines=list(LINES),
        cells=review_cells(),
        report=config["snakemake_report"],
        comparisons=[[f"{s}: {a} against {b}", comparison_file("html", s, a, b)] for s, a, b in COMPARE],
    log:
        review_log(),
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/review_run.py"


checkpoint takt_gaps:
    message:
        "Where the fronts of {wildcards.station}/{wildcards.scenario} are too coarse: the time-constrained solves"
    input:
        segments=PATHS["report_station"]["segments"],
        station=PATHS["report_station"]["station"],
    output:
        points=PATHS["takt_gaps"]["points"],
    params:
        station=lambda wc: f"{wc.station}/{wc.scenario}",
        takt=station_takt,
        refine=lambda wc: takt_refine(),
    log:
        PATHS["takt_gaps"]["log"],
    priority: PRIORITY_CHAIN
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/takt_gaps.py"


# Where a segment's front from the sweep is too coarse (config takt_refine, issue 30): step (iii) once more
# within a travel time, the least electrical energy (the points: the checkpoint takt_gaps).
rule solve_takt_point:
    message:
        "Solving {wildcards.station}/{wildcards.scenario} {wildcards.segment} within {wildcards.tb} s (least electrical energy)"
    input:
        start=takt_point_start,
        points=takt_points_files,
    output:
        trajectory=PATHS["solve_takt_point"]["trajectory"],
        iterations=PATHS["solve_takt_point"]["iterations"],
        summary=PATHS["solve_takt_point"]["summary"],
    params:
        **run_params(point=takt_point_params),
    log:
        PATHS["solve_takt_point"]["log"],
    priority: PRIORITY_CHAIN
    threads: 1
    resources:
        mem_mb=1000,
        runtime=30,
    conda:
        "../envs/ecomotion.yaml"
    shell:
        run_script("solve_takt_point")


rule collect_takt_points:
    message:
        "Collecting the time-constrained solves of {wildcards.station}/{wildcards.scenario}"
    input:
        stats=takt_point_files("summary"),
    output:
        table=PATHS["collect_takt_points"]["table"],
    log:
        PATHS["collect_takt_points"]["log"],
    priority: PRIORITY_CHAIN
    threads: 1
    resources:
        mem_mb=400,
        runtime=5,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/collect_takt_points.py"


rule report_takt:
    message:
        "Energy at takt of {wildcards.station}/{wildcards.scenario}: the segments' fronts and their allocation"
    input:
        segments=PATHS["report_station"]["segments"],
        station=PATHS["report_station"]["station"],
        points=takt_points_table,
    output:
        fronts=PATHS["report_takt"]["fronts"],
        table=PATHS["report_takt"]["table"],
        text=PATHS["report_takt"]["text"],
    params:
        station=lambda wc: f"{wc.station}/{wc.scenario}",
        takt=station_takt,
    log:
        PATHS["report_takt"]["log"],
    priority: PRIORITY_CHAIN
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/report_takt.py"


rule export_takt:
    message:
        "Exporting the cycle of {wildcards.station}/{wildcards.scenario} at its allocation at takt (MCAP, Parquet)"
    input:
        table=PATHS["report_takt"]["table"],
        trajectories=takt_trajectory_files,
        points=takt_points_files,
    output:
        mcap=PATHS["export_takt"]["mcap"],
        samples=PATHS["export_takt"]["samples"],
    params:
        station=station_part,
        title=lambda wc: f"{wc.station}/{wc.scenario}",
        trajectory_keys=takt_trajectory_keys,
        rate_hz=SAMPLE_RATE_HZ,
    log:
        PATHS["export_takt"]["log"],
    threads: 1
    resources:
        mem_mb=800,
        runtime=5,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/export_takt.py"


rule program_takt:
    message:
        "Robot programs of {wildcards.station}/{wildcards.scenario} at its allocation at takt"
    input:
        table=PATHS["report_takt"]["table"],
        trajectories=takt_trajectory_files,
        points=takt_points_files,
        moves=PATHS["approach_moves"]["trajectories"],
        sequence=order_inputs,
    output:
        replay=PATHS["program_takt"]["replay"],
        text=PATHS["program_takt"]["text"],
        files=directory(PATHS["program_takt"]["files"]),
    params:
        station=program_station,
        names=segment_names,
        title=lambda wc: f"{wc.station}/{wc.scenario}",
        trajectory_keys=takt_trajectory_keys,
        **{k: (lambda wc, k=k: program_params(wc)[k]) for k in ("formats", "locked_deg", "tool", "program")},
    log:
        PATHS["program_takt"]["log"],
    priority: PRIORITY_LONG
    threads: 1
    resources:
        mem_mb=1000,
        runtime=30,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/program_takt.py"


rule playback_takt:
    message:
        "3D playback of the cycle of {wildcards.station}/{wildcards.scenario} at its allocation at takt (HTML, MCAP)"
    input:
        table=PATHS["report_takt"]["table"],
        trajectories=takt_trajectory_files,
        points=takt_points_files,
        moves=PATHS["approach_moves"]["trajectories"],
    output:
        **layout.outputs("playback_takt"),
    params:
        station=playback_part,
        visual_meshes=lambda wc: job_params.visual_meshes(prepared_of(wc)),
        robot=lambda wc: layout.station_robot(wc.station) or "robot",
        title=lambda wc: f"{wc.station}/{wc.scenario}",
        trajectory_keys=takt_trajectory_keys,
        fps=PLAYBACK_FPS,
        rate_hz=PLAYBACK_MCAP_HZ,
    log:
        PATHS["playback_takt"]["log"],
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/playback_takt.py"
