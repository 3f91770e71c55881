# Lines (issue 13): a line's stations run as station runs (the same cached jobs); this rule joins their
# station tables into the line table (with every station's allocation at the line's takt, issue 30), its
# text, the takt figure and the energy-at-takt figure (inputs and params: common_report.smk).


rule report_line:
    message:
        "Line {wildcards.line}: stations against the takt"
    input:
        stations=line_station_tables,
        fronts=line_station_fronts,
    output:
        table=PATHS["report_line"]["table"],
        text=PATHS["report_line"]["text"],
        png=report(PATHS["report_line"]["png"], caption="../report/takt.rst", category="lines",
                   subcategory="{line}", labels={"figure": "takt"}),
        svg=PATHS["report_line"]["svg"],
        energy_png=report(PATHS["report_line"]["energy_png"], caption="../report/energy_at_takt.rst",
                          category="lines", subcategory="{line}", labels={"figure": "energy at takt"}),
        energy_svg=PATHS["report_line"]["energy_svg"],
    params:
        line=line_record,
    log:
        PATHS["report_line"]["log"],
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    conda:
        "../envs/ecomotion.yaml"
    script:
        "../scripts/report_line.py"
