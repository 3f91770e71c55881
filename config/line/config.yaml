# The built-in line (lines/body_line.yaml): stud_welding and rear_floor as station runs, then the line
# table, its text and the takt figure in results/lines/body_line/ (make line):
#   snakemake --cores 2 --configfile config/line/config.yaml
stations:
  - stud_welding
lines:
  - body_line
# where a station's allocation at the takt leaves slack (rear_floor: about 20 s), the segments it puts on their
# slowest front point are solved once more beyond it: the least electrical energy within a share of the slack
takt_refine:
  slow_end: true
# this run's review page and its Snakemake report (make line; it links to the report)
review_page: results/lines/review.html
snakemake_report: results/lines/report.html
