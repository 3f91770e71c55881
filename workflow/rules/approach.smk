# The approach and depart moves at the welds: one job per station and scenario (independent of c_e).


rule approach_moves:
    message:
        "Approach and depart moves of {wildcards.station}/{wildcards.scenario}"
    output:
        table=PATHS["approach_moves"]["table"],
        trajectories=PATHS["approach_moves"]["trajectories"],
    params:
        moves=lambda wc: job_params.approach_params(prepared_of(wc)),  # the whole definition: welds, settings
    log:
        PATHS["approach_moves"]["log"],
    priority: PRIORITY_LONG
    threads: 1
    resources:
        mem_mb=500,
        runtime=20,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/approach_moves.py"
