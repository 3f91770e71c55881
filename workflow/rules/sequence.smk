# Weld sequencing (sequence.order optimise): every ordered pair of cycle points planned and velocity-tuned
# as its own cached job, then the order over their costs (a checkpoint: which pair each segment is, is
# known once it ran); each segment copies its pair's path (order_path) and runs steps (ii) and (iii) as
# any station's. Inputs and params: common.smk.


rule sweep_pair:
    message:
        "Weld pair {wildcards.station}/{wildcards.scenario} {wildcards.origin} -> {wildcards.target}"
    output:
        path=PATHS["sweep_pair"]["path"],
        stats=PATHS["sweep_pair"]["stats"],
        pair=PATHS["sweep_pair"]["pair"],
    params:
        **run_params(pair=pair_params),
    log:
        PATHS["sweep_pair"]["log"],
    threads: 1
    resources:
        mem_mb=500,
        runtime=15,
    conda:
        "../envs/ecomotion.yaml"
    shell:
        run_script("sweep_pair")


checkpoint order_welds:
    message:
        "Weld order of {wildcards.station}/{wildcards.scenario} over its pair costs"
    input:
        pairs=pair_files,
    output:
        order=PATHS["order_welds"]["order"],
        pairs=PATHS["order_welds"]["pairs"],
        orders=PATHS["order_welds"]["orders"],
        text=PATHS["order_welds"]["text"],
    params:
        sequence=lambda wc: prepared_of(wc).sequence,
        names=lambda wc: list(prepared_of(wc).weld_names),
        station=lambda wc: f"{wc.station}/{wc.scenario}",
    log:
        PATHS["order_welds"]["log"],
    threads: 1
    resources:
        mem_mb=500,
        runtime=10,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/order_welds.py"


rule order_path:
    message:
        "Path of {wildcards.station}/{wildcards.scenario} {wildcards.segment}: its pair in the weld order"
    input:
        unpack(order_path_inputs),
    output:
        path=PATHS["order_path"]["path"],
        stats=PATHS["order_path"]["stats"],
    params:
        **run_params(index=lambda wc: int(wc.segment[3:])),
    log:
        PATHS["order_path"]["log"],
    threads: 1
    resources:
        mem_mb=300,
        runtime=5,
    conda:
        "../envs/ecomotion.yaml"
    shell:
        run_script("order_path")
