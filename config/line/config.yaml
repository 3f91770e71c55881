# The built-in line (lines/body_line.yaml): stud_welding and rear_floor as station runs, then the line
# table, its text and the takt figure in results/lines/body_line/ (make line):
#   snakemake --cores 2 --configfile config/line/config.yaml
stations:
  - stud_welding
lines:
  - body_line
# this run's review page and its Snakemake report (make line; it links to the report)
review_page: results/lines/review.html
snakemake_report: results/lines/report.html
