# ecomotion defaults; every key is documented in config/README.md.
stations_dir: stations
stations:
  - stud_welding
  - two_dof
# Named scenarios: overrides of the stations' settings (N, clearance_m, energy_weights, planner, drives, ...).
# Results of a scenario go to results/<station>/<scenario>/, so scenarios never overwrite each other.
# base: the stations as their files say (the drive model where the robot has motor data, the torque-rate
# limit); paper: the paper's model and method, rigid-body dynamics without the drives and without a rate
# limit, the wrist free but for the regularisation
# (make paper: Table II as the paper's method gives it, README "Headline").
scenarios:
  base: {}
  paper:
    drives: {rotor_inertia: false, friction: false}
    torque_rate: {enabled: false}
    optimization: {wrist_turns: false}
  # base without the torque-rate limit: only the segment of rate_figure runs in it
  no_rate:
    torque_rate: {enabled: false}
# The figure of one segment's torques with and without the torque-rate limit (the review report).
rate_figure: {station: stud_welding, scenario: base, without: no_rate, segment: seg07, ce: 1.0e-8}
run_scenarios:
  - base
# Lines (lines/<name>.yaml): their stations join the run; results/lines/<name>/ gets the line table
# (the built-in line: make line, i.e. --configfile config/line/config.yaml).
lines: []
# The robot programs of every station and weight (docs/programs.md): ROS 2 for every robot,
# URScript for the UR joints, RAPID for the built-in IRB 6640; each replayed and checked.
program:
  ros2: {rate_hz: 500.0, tolerance_rad: 1.0e-4}
  urscript: {period_s: 0.002, lookahead_time_s: 0.03, gain: 2000, tolerance_rad: 1.0e-4}
  rapid: {min_move_s: 0.02, max_move_s: 0.2, max_stretch: 1.5}
