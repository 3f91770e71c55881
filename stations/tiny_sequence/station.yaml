# A small station for the weld-sequencing tests: three studs in a row on a table, written in a zig-zag
# order (left, right, middle). The best closed tour from home visits them in a row, either way round.
name: tiny_sequence
description: Test station - IRB 6640, three studs in a row on a table, listed out of order.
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
  - {name: table, type: box, size: [0.8, 1.6, 0.6], xyz: [1.7, 0, 0.3]}
home:
  joints_deg: [0, -20, 10, 0, 60, 0]
welds:
  - {name: left, tcp: {xyz: [1.6, -0.5, 0.6], normal: [0, 0, 1], spin_deg: 90}}
  - {name: right, tcp: {xyz: [1.6, 0.5, 0.6], normal: [0, 0, 1], spin_deg: 90}}
  - {name: middle, tcp: {xyz: [1.6, 0.0, 0.6], normal: [0, 0, 1], spin_deg: 90}}
settings:
  N: 10
  clearance_m: 0.01
  energy_weights: [0.0]
  planner: {time_limit_s: 10.0}
  process: {weld_time_s: 0.8}
  sequence: {order: optimise}
