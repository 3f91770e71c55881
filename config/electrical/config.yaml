# stud_welding with the electrical objective J = T + c_el E_el, swept over the station's electrical_weights
# (issue 12), with the default dynamics (the drive model, the torque-rate limit):
#   snakemake --cores 2 --configfile config/electrical/config.yaml
# Results go to results/stud_welding/electrical/, beside the default run's results/stud_welding/base/.
stations_dir: stations
stations:
  - stud_welding
scenarios:
  electrical:
    objective: electrical
run_scenarios:
  - electrical
# this run's review page and its Snakemake report (make electrical; it links to the report)
review_page: results/electrical_review.html
snakemake_report: results/electrical_report.html
