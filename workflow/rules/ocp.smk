# Step (iii): nonlinear optimal control with trust regions, per segment and energy weight.


rule solve_ocp:
    message:
        "Optimising {wildcards.station}/{wildcards.scenario} {wildcards.segment} c_e={wildcards.ce}"
    input:
        **segment_inputs("solve_ocp"),
    output:
        trajectory=PATHS["solve_ocp"]["trajectory"],
        iterations=PATHS["solve_ocp"]["iterations"],
        summary=PATHS["solve_ocp"]["summary"],
    params:
        **run_params(ocp=ocp_params),
    log:
        PATHS["solve_ocp"]["log"],
    threads: 1
    resources:
        mem_mb=1000,
        runtime=30,
    conda:
        "../envs/ecomotion.yaml"
    shell:
        run_script("solve_ocp")


rule collect_ocp:
    message:
        "Collecting the optimisation summaries of {wildcards.station}/{wildcards.scenario}"
    input:
        stats=lambda wc: per_segment_ce(PATHS["solve_ocp"]["summary"], wc.station, wc.scenario),
    output:
        table=PATHS["collect_ocp"]["table"],
    log:
        PATHS["collect_ocp"]["log"],
    priority: PRIORITY_CHAIN
    threads: 1
    resources:
        mem_mb=400,
        runtime=5,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/collect_tables.py"
