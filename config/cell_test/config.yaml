# Test overlay: the two-robot coordination cell only (two IRB 6640s, two joints each, whose swings cross).
stations_dir: stations
stations:
  - tiny_cell
scenarios:
  base: {}
run_scenarios:
  - base
