# The built-in stations with the paper's model: rigid-body dynamics, no drive model, no torque-rate limit
# (the scenario paper of config/config.yaml): Table II as the paper's method gives it.
#   snakemake --cores 2 --configfile config/paper/config.yaml      (make paper)
# Results go to results/<station>/paper/, beside the default run's results/<station>/base/.
run_scenarios:
  - paper
# this run's review page and its Snakemake report (make paper; it links to the report)
review_page: results/paper_review.html
snakemake_report: results/paper_report.html
