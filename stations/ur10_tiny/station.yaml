# A tiny station for the tests: the UR10 exactly as example-robot-data ships it (package:// collision
# meshes), two welds on a table with a low wall between them (3 segments), a coarse grid.
name: ur10_tiny
description: Test station - UR10 (example-robot-data, as shipped), two welds on a table with a wall between them.
robot:
  model: ur10
tool:
  name: stud_gun
  mass_kg: 3.0
  com: [0, 0, 0.08]
  inertia_kgm2: [0.01, 0.01, 0.004, 0, 0, 0]
  tcp: {xyz: [0, 0, 0.2]}
  collision:
    - {name: gun_body, type: capsule, radius: 0.04, length: 0.1, xyz: [0, 0, 0.08]}
    - {name: nozzle, type: capsule, radius: 0.015, length: 0.04, xyz: [0, 0, 0.165]}
environment:
  - {name: table, type: box, size: [0.5, 1.0, 0.3], xyz: [0.8, 0, 0.15]}
  - {name: wall, type: box, size: [0.4, 0.03, 0.15], xyz: [0.8, 0, 0.375]}
home:
  joints_deg: [0, -90, 90, -90, -90, 0]
welds:
  - {name: left, tcp: {xyz: [0.75, -0.25, 0.35], normal: [0, 0, 1], spin_deg: 0}}
  - {name: right, tcp: {xyz: [0.75, 0.25, 0.35], normal: [0, 0, 1], spin_deg: 0}}
settings:
  N: 10
  clearance_m: 0.01
  energy_weights: [0.0, 1.0e-8]
  planner: {time_limit_s: 10.0}
