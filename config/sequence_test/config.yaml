# Test overlay: the weld-sequencing station only (sequence.order optimise in its file).
stations_dir: stations
stations:
  - tiny_sequence
scenarios:
  base: {}
run_scenarios:
  - base
