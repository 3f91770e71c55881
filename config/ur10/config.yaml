# The UR10 cell of issue 16: the UR10 exactly as example-robot-data ships it, five studs, two weights.
stations_dir: stations
stations:
  - ur10_cell
scenarios:
  base: {}
run_scenarios:
  - base
