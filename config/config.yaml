# ecomotion defaults; every key is documented in config/README.md.
stations_dir: stations
stations:
  - stud_welding
  - two_dof
# Named scenarios: overrides of the stations' settings (N, clearance_m, energy_weights, planner).
# Results of a scenario go to results/<station>/<scenario>/, so scenarios never overwrite each other.
scenarios:
  base: {}
run_scenarios:
  - base
# Lines (lines/<name>.yaml): their stations join the run; results/lines/<name>/ gets the line table
# (the built-in line: make line, i.e. --configfile config/line/config.yaml).
lines: []
