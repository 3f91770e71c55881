# A tiny station for the tests: the UFACTORY xArm 7 exactly as example-robot-data ships it (package://
# collision meshes, flange link_eef), two welds on a table with a low wall between them (3 segments).
name: xarm7_tiny
description: Test station - xArm 7 (example-robot-data, as shipped), two welds on a table with a wall between them.
robot:
  model: xarm7
tool:
  name: stud_gun
  mass_kg: 1.0
  com: [0, 0, 0.05]
  inertia_kgm2: [0.002, 0.002, 0.001, 0, 0, 0]
  tcp: {xyz: [0, 0, 0.14]}
  collision:
    - {name: gun_body, type: capsule, radius: 0.03, length: 0.06, xyz: [0, 0, 0.05]}
    - {name: nozzle, type: capsule, radius: 0.01, length: 0.05, xyz: [0, 0, 0.105]}  # to the TCP at 0.14 m
environment:
  - {name: table, type: box, size: [0.3, 0.7, 0.1], xyz: [0.45, 0, 0.05]}
  - {name: wall, type: box, size: [0.25, 0.02, 0.1], xyz: [0.45, 0, 0.15]}
home:
  joints_deg: [0, -30, 0, 30, 0, 60, 0]
welds:
  - {name: left, tcp: {xyz: [0.42, -0.15, 0.1], normal: [0, 0, 1], spin_deg: 0}}
  - {name: right, tcp: {xyz: [0.42, 0.15, 0.1], normal: [0, 0, 1], spin_deg: 0}}
settings:
  N: 10
  clearance_m: 0.01
  energy_weights: [0.0, 1.0e-6]
  planner: {time_limit_s: 10.0}
