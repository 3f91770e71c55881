# stud_welding in the scenarios base and paper of config/config.yaml side by side (make compare): both run
# (after make run and make paper their jobs are cached), then results/comparisons/stud_welding/base-vs-paper/
# gets comparison.parquet, inputs.parquet and comparison.html, linked from the run's review page
# results/compare_review.html.
#   snakemake --cores 2 --configfile config/compare/config.yaml
stations:
  - stud_welding
compare:
  - {station: stud_welding, a: base, b: paper}
review_page: results/compare_review.html
snakemake_report: results/compare_report.html
