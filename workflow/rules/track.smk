# Tracking under model error: every optimised motion of a station at one weight tracked by LQR and PD on
# perturbed arms (settings.tracking), and the station's table and figure over its weights.


rule track_trajectory:
    message:
        "Tracking the motions of {wildcards.station}/{wildcards.scenario} at c_e={wildcards.ce} (LQR, PD, perturbed)"
    input:
        optimized=cycle_files("optimized"),
    output:
        table=PATHS["track_trajectory"]["table"],
        gains=PATHS["track_trajectory"]["gains"],
    params:
        track=lambda wc: job_params.track_params(prepared_of(wc), float(wc.ce)),
    log:
        PATHS["track_trajectory"]["log"],
    priority: PRIORITY_LONG
    threads: 1
    resources:
        mem_mb=1500,
        runtime=60,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/track_trajectory.py"


rule report_tracking:
    message:
        "Tracked clearance of {wildcards.station}/{wildcards.scenario} against d_c, every weight"
    input:
        tables=tracking_tables,
    output:
        table=PATHS["report_tracking"]["table"],
        html=report(PATHS["report_tracking"]["html"], caption="../report/tracking_table.rst",
                    category=REPORT_CATEGORY, subcategory="all weights", labels={"figure": "tracking table"}),
        png=report(PATHS["report_tracking"]["png"], caption="../report/tracking.rst", category=REPORT_CATEGORY,
                   subcategory="all weights", labels={"figure": "tracked clearance"}),
        svg=PATHS["report_tracking"]["svg"],
    params:
        title=lambda wc: f"{wc.station}/{wc.scenario}",
    log:
        PATHS["report_tracking"]["log"],
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/report_tracking.py"
