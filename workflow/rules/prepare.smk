# The station, checked once per station and scenario: the configurations of every weld (inverse
# kinematics of TCP welds), digests and segments, which every other job loads without solving.


rule prepare_station:
    message:
        "Preparing {wildcards.station}/{wildcards.scenario}: the checked station and its segments"
    output:
        station=PATHS["prepare_station"]["station"],
    params:
        prepare=prepare_params,
    log:
        PATHS["prepare_station"]["log"],
    threads: 1
    resources:
        mem_mb=500,
        runtime=10,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/prepare_station.py"
