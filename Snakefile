# ecomotion: energy-efficient, collision-free robot motion between welds (Bjorkenstam et al.).
# Composition only: configuration, includes and the targets. See README.md.

import sys

from ecomotion.jobs.outcome import run_summary


configfile: "config/config.yaml"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/prepare.smk"
include: "workflow/rules/plan.smk"
include: "workflow/rules/sequence.smk"
include: "workflow/rules/approach.smk"
include: "workflow/rules/timing.smk"
include: "workflow/rules/ocp.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/program.smk"
include: "workflow/rules/track.smk"
include: "workflow/rules/line.smk"
include: "workflow/rules/cell.smk"


rule all:
    input:
        [
            PATHS["report_station"]["comparison"].format(station=station, scenario=scenario)
            for station, scenario in STATIONS
        ],
        report_targets(),
        [PATHS["report_line"][k].format(line=name) for name in LINES for k in ("table", "text", "png")],
        cell_targets(),
        compare_targets(),
        config["review_page"],
    default_target: True


# A run whose stations lack a trajectory for some segment ends with their summary and status 1,
# unless the config allows it (allow_incomplete: sweeps that expect failures).
onsuccess:
    print_comparisons()
    incomplete = run_summary(STATIONS)
    if incomplete:
        print("\n".join(incomplete), file=sys.stderr)
        if not config["allow_incomplete"]:
            sys.exit(1)


# Snakemake reruns a job when its rule or script changes; the package modules its script imports are
# tracked by a param of every rule with a script: the digest of their code (ecomotion/jobs/code.py).
# Their parsed records are kept in the derived-data store (results/.cache unless ECOMOTION_CACHE_DIR says
# otherwise), by the digest of each file.
track_library_code(workflow.rules, code_store())
