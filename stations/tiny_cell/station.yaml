# Two IRB 6640s restricted to joints 1 and 2, 3.4 m apart, each swinging its arm across the middle of
# the cell to one weld: moving at the same time they would meet there (the coordination test cell).
name: tiny_cell
description: Two IRB 6640 (joints 1 and 2 free) facing each other 3.4 m apart; their swings to the welds cross in the middle.
robots:
  - name: left
    avoid: coordinated
    robot:
      model: irb6640
      locked_joints_deg: {joint_3: 0, joint_4: 0, joint_5: 45, joint_6: 0}
    tool: &gun
      name: stud_gun
      mass_kg: 28.0
      com: [0, 0.03, 0.16]
      inertia_kgm2: [0.45, 0.5, 0.12, 0, 0, 0]
      tcp: {xyz: [0, 0, 0.42]}
      collision:
        - {name: gun_body, type: capsule, radius: 0.07, length: 0.2, xyz: [0, 0, 0.17]}
        - {name: nozzle, type: capsule, radius: 0.025, length: 0.1, xyz: [0, 0, 0.345]}
    home: {joints_deg: [-60, -10]}
    welds:
      - {name: spot_l, joints_deg: [25, 35]}
  - name: right
    avoid: coordinated
    robot:
      model: irb6640
      base: {xyz: [3.4, 0, 0], rpy_deg: [0, 0, 180]}
      locked_joints_deg: {joint_3: 0, joint_4: 0, joint_5: 45, joint_6: 0}
    tool: *gun
    home: {joints_deg: [-60, -10]}
    welds:
      - {name: spot_r, joints_deg: [25, 35]}
environment:
  - {name: floor, type: box, size: [7.0, 4.0, 0.02], xyz: [1.7, 0, -0.011]}
settings:
  N: 30
  clearance_m: 0.01
  approach_mm: 0
  allow_zero_approach: true
  energy_weights: [0.0]
  planner: {algorithm: RRTConnect, time_limit_s: 5.0, seed: 1, simplify: true}
  process: {weld_time_s: 0.5, fixed_time_s: 0.0}
