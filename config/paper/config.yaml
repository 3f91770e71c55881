# The built-in stations with the paper's model: rigid-body dynamics, no drive model, no torque-rate limit
# (the scenario paper of config/config.yaml): Table II as the paper's method gives it.
#   snakemake --cores 2 --configfile config/paper/config.yaml      (make paper)
# Results go to results/<station>/paper/, beside the default run's results/<station>/base/.
run_scenarios:
  - paper
# the Snakemake report of this run (make paper), linked from results/review.html
snakemake_report: results/paper_report.html
