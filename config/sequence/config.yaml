# Weld sequencing on the built-in station (make sequence): stud_welding in the file's order (base, the
# results of make run) and with the order optimised (sequenced: 506 pair jobs, the order, steps i-iii on it).
stations_dir: stations
stations:
  - stud_welding
scenarios:
  base: {}
  sequenced:
    sequence: {order: optimise}
run_scenarios:
  - base
  - sequenced
# this run's review page and its Snakemake report (make sequence; it links to the report)
review_page: results/sequence_review.html
snakemake_report: results/sequence_report.html
