# The paper's Fig. 3 case: only joints 2 and 3 of the IRB 6640 move (the others are locked),
# and a wall lies across the straight joint-space line between the two configurations.
name: two_dof
description: IRB 6640 restricted to joints 2 and 3, moving over a wall that the straight joint-space line hits (the paper's Fig. 3).
robot:
  model: irb6640
  locked_joints_deg: {joint_1: 0, joint_4: 0, joint_5: 45, joint_6: 0}
tool:
  name: stud_gun
  mass_kg: 28.0
  com: [0, 0.03, 0.16]
  inertia_kgm2: [0.45, 0.5, 0.12, 0, 0, 0]
  tcp: {xyz: [0, 0, 0.42]}  # the nozzle's end: the paper's two-joint case keeps its tool geometry, modelled to the TCP
  collision:
    - {name: gun_body, type: capsule, radius: 0.07, length: 0.2, xyz: [0, 0, 0.17]}
    - {name: nozzle, type: capsule, radius: 0.025, length: 0.1, xyz: [0, 0, 0.345]}
environment:
  - {name: wall, type: box, size: [0.10, 1.2, 1.20], xyz: [2.10, 0, 0.60]}
  - {name: floor, type: box, size: [5.0, 4.0, 0.02], xyz: [0.8, 0, -0.011]}
home:
  joints_deg: [34, -14]
welds:
  - {name: near, joints_deg: [-4, 30]}
settings:
  N: 50
  clearance_m: 0.01
  approach_mm: 0  # two joints cannot follow a straight TCP line along the tool axis
  allow_zero_approach: true
  energy_weights: [0.0, 1.0e-8]
