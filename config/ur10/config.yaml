# The UR10 cell of issue 16: the UR10 exactly as example-robot-data ships it, five studs, two weights.
stations_dir: stations
stations:
  - ur10_cell
scenarios:
  base: {}
run_scenarios:
  - base
# this run's review page and its Snakemake report (make ur10; it links to the report)
review_page: results/ur10_review.html
snakemake_report: results/ur10_report.html
