# Step (i): one collision-free path per segment (independent of the energy weight).


rule plan_path:
    message:
        "Planning {wildcards.station}/{wildcards.scenario} {wildcards.segment}"
    output:
        path=PATHS["plan_path"]["path"],
        stats=PATHS["plan_path"]["stats"],
    params:
        **run_params(segment=plan_params),
    log:
        PATHS["plan_path"]["log"],
    threads: 1
    resources:
        mem_mb=500,
        runtime=10,
    conda:
        "../envs/ecomotion.yaml"
    shell:
        run_script("plan_path")


rule collect_plans:
    message:
        "Collecting the planning statistics of {wildcards.station}/{wildcards.scenario}"
    input:
        stats=plan_stats,
    output:
        table=PATHS["collect_plans"]["table"],
    log:
        PATHS["collect_plans"]["log"],
    priority: PRIORITY_CHAIN
    threads: 1
    resources:
        mem_mb=400,
        runtime=5,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/collect_tables.py"
