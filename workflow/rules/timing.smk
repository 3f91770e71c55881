# Step (ii): velocity tuning along each planned path, per segment and energy weight.


rule tune_velocity:
    message:
        "Velocity tuning {wildcards.station}/{wildcards.scenario} {wildcards.segment} c_e={wildcards.ce}"
    input:
        unpack(tune_inputs),
    output:
        trajectory=PATHS["tune_velocity"]["trajectory"],
        summary=PATHS["tune_velocity"]["summary"],
    params:
        **run_params(timing=timing_params),
    log:
        PATHS["tune_velocity"]["log"],
    threads: 1
    resources:
        mem_mb=500,
        runtime=10,
    conda:
        "../envs/ecomotion.yaml"
    shell:
        run_script("tune_velocity")


rule collect_tuning:
    message:
        "Collecting the velocity-tuning summaries of {wildcards.station}/{wildcards.scenario}"
    input:
        stats=lambda wc: per_segment_ce(PATHS["tune_velocity"]["summary"], wc.station, wc.scenario),
    output:
        table=PATHS["collect_tuning"]["table"],
    log:
        PATHS["collect_tuning"]["log"],
    priority: PRIORITY_CHAIN
    threads: 1
    resources:
        mem_mb=400,
        runtime=5,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/collect_tables.py"
