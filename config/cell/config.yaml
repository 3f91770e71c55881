# The two-robot station of the paper's Fig. 4 (make cell): both IRB 6640s planned, tuned and optimised as
# the stations fig4_cell.left and fig4_cell.right, then coordinated in time (results/fig4_cell/base/cell/).
stations_dir: stations
stations:
  - fig4_cell
scenarios:
  base: {}
run_scenarios:
  - base
# each robot's segments that its allocation at the takt leaves on their slowest front point solved once more
# beyond it (the least electrical energy within a share of the slack), then the cell coordinated at takt
takt_refine:
  slow_end: true
# this run's review page and its Snakemake report (make cell; it links to the report)
review_page: results/cell_review.html
snakemake_report: results/cell_report.html
