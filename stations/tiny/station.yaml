# A tiny station for the tests: two welds (3 segments), a wall between them, a coarse grid.
name: tiny
description: Test station - IRB 6640, two welds on a table with a wall between them.
robot:
  model: irb6640
tool:
  name: stud_gun
  mass_kg: 28.0
  com: [0, 0.03, 0.16]
  inertia_kgm2: [0.45, 0.5, 0.12, 0, 0, 0]
  tcp: {xyz: [0, 0, 0.45]}
  collision:
    - {name: gun_body, type: capsule, radius: 0.07, length: 0.2, xyz: [0, 0, 0.17]}
    - {name: nozzle, type: capsule, radius: 0.025, length: 0.1, xyz: [0, 0, 0.345]}
    - {name: stud_tip, type: capsule, radius: 0.008, length: 0.024, xyz: [0, 0, 0.43]}
environment:
  - {name: table, type: box, size: [0.8, 1.4, 0.6], xyz: [1.7, 0, 0.3]}
  - {name: wall, type: box, size: [0.6, 0.04, 0.35], xyz: [1.7, 0, 0.775]}
home:
  joints_deg: [0, -20, 10, 0, 60, 0]
welds:
  - {name: left, tcp: {xyz: [1.6, -0.3, 0.6], normal: [0, 0, 1], spin_deg: 90}}
  - {name: right, tcp: {xyz: [1.6, 0.3, 0.6], normal: [0, 0, 1], spin_deg: 90}}
settings:
  N: 10
  clearance_m: 0.01
  energy_weights: [0.0, 1.0e-8]
  planner: {time_limit_s: 10.0}
