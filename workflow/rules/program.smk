# The robot programs of a station's whole cycle at every weight (ecomotion.export.program): the formats
# the robot has, each read back, replayed and checked; a cell's robot with the waits of its schedule.
# No algorithms here.


rule export_program:
    message:
        "Robot programs of {wildcards.station}/{wildcards.scenario} at c_e={wildcards.ce}"
    input:
        tuned=cycle_files("velocity_tuned"),
        optimized=cycle_files("optimized"),
        moves=PATHS["approach_moves"]["trajectories"],
        sequence=order_inputs,
        schedule=program_schedule,
    output:
        replay=PATHS["export_program"]["replay"],
        text=PATHS["export_program"]["text"],
        files=directory(PATHS["export_program"]["files"]),
    params:
        station=program_station,
        names=segment_names,
        title=lambda wc: f"{wc.station}/{wc.scenario}",
        c_e=lambda wc: float(wc.ce),
        robot=lambda wc: layout.station_robot(wc.station) or "",
        **{k: (lambda wc, k=k: program_params(wc)[k]) for k in ("formats", "locked_deg", "tool", "program")},
    log:
        PATHS["export_program"]["log"],
    priority: PRIORITY_LONG
    threads: 1
    resources:
        mem_mb=1000,
        runtime=30,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/export_program.py"
