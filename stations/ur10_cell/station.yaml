# A UR10 welding cell: the UR10 exactly as example-robot-data ships it (package:// collision meshes, no
# hand edits; its self-collision pairs derived by default), a 3 kg stud gun, five studs on two boxes on
# a table, a wall behind the robot and a low fence between the boxes.
name: ur10_cell
description: One UR10 (example-robot-data, as shipped) with a stud gun welding five studs on two boxes, a wall behind it.
robot:
  model: ur10
tool:
  name: stud_gun
  mass_kg: 3.0
  com: [0, 0.01, 0.08]
  inertia_kgm2: [0.012, 0.012, 0.004, 0, 0, 0]
  tcp: {xyz: [0, 0, 0.22]}
  collision:
    - {name: gun_body, type: capsule, radius: 0.045, length: 0.1, xyz: [0, 0, 0.08]}
    - {name: feeder, type: box, size: [0.05, 0.04, 0.08], xyz: [0, 0.06, 0.07]}
    - {name: nozzle, type: capsule, radius: 0.015, length: 0.07, xyz: [0, 0, 0.17]}  # to the TCP: the whole tool is checked
environment:
  - {name: table, type: box, size: [0.7, 1.4, 0.4], xyz: [0.85, 0, 0.2]}
  - {name: box_left, type: box, size: [0.3, 0.35, 0.15], xyz: [0.8, -0.35, 0.475]}
  - {name: box_right, type: box, size: [0.3, 0.35, 0.2], xyz: [0.8, 0.35, 0.5]}
  - {name: fence, type: box, size: [0.5, 0.03, 0.35], xyz: [0.85, 0, 0.575]}
  - {name: wall, type: box, size: [0.05, 2.4, 1.8], xyz: [-0.45, 0, 0.9]}
  - {name: floor, type: box, size: [2.4, 2.4, 0.02], xyz: [0.4, 0, -0.011]}
home:
  joints_deg: [0, -100, 100, -90, -90, 0]
welds:
  - {name: s1, tcp: {xyz: [0.72, -0.45, 0.55], normal: [0, 0, 1], spin_deg: 0}}
  - {name: s2, tcp: {xyz: [0.88, -0.25, 0.55], normal: [0, 0, 1], spin_deg: 0}}
  - {name: s3, tcp: {xyz: [0.72, 0.28, 0.60], normal: [0, 0, 1], spin_deg: 0}}
  - {name: s4, tcp: {xyz: [0.78, 0.42, 0.60], normal: [0, 0, 1], spin_deg: 0}}
  - {name: s5, tcp: {xyz: [0.84, 0.30, 0.60], normal: [0, 0, 1], spin_deg: 0}}
settings:
  N: 30
  clearance_m: 0.01
  energy_weights: [0.0, 1.0e-5]
  planner: {time_limit_s: 60.0, simplify_time_limit_s: 10.0}
