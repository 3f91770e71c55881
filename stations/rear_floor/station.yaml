# The second station of the built-in body line (lines/body_line.yaml): a different part on a different
# fixture, the same robot, tool and cell as stud_welding. Two weights keep its run short.
name: rear_floor
description: 'The second station of the body line: one ABB IRB 6640-185/2.80 with the stud gun of stud_welding welding
  8 studs on a rear floor panel with a cross member, on a lower fixture with two clamps, in the same fenced cell.'
robot:
  model: irb6640
  base:
    xyz: [0, 0, 0]
    rpy_deg: [0, 0, 0]
tool:
  name: stud_gun
  mass_kg: 28.0
  com: [0, 0.03, 0.16]
  inertia_kgm2: [0.45, 0.5, 0.12, 0, 0, 0.0]
  tcp:
    xyz: [0, 0, 0.45]
    rpy_deg: [0, 0, 0]
  collision:
  - name: gun_body
    type: capsule
    radius: 0.07
    length: 0.2
    xyz: [0, 0, 0.17]
  - name: feeder
    type: box
    size: [0.1, 0.08, 0.16]
    xyz: [0, 0.1, 0.15]
  - name: nozzle
    type: capsule
    radius: 0.025
    length: 0.1
    xyz: [0, 0, 0.345]
  - name: stud_tip
    type: capsule
    radius: 0.008
    length: 0.024
    xyz: [0, 0, 0.43]
environment:
- name: fixture
  type: box
  size: [0.8, 1.4, 0.74]
  xyz: [1.6, 0, 0.37]
- name: rear_floor
  type: box
  size: [0.7, 1.3, 0.004]
  xyz: [1.6, 0, 0.742]
- name: cross_member
  type: box
  size: [0.12, 1.2, 0.1]
  xyz: [1.6, 0, 0.794]
- name: spare_wheel_well
  type: box
  size: [0.3, 0.4, 0.12]
  xyz: [1.85, 0, 0.684]
- name: clamp_1
  type: box
  size: [0.08, 0.08, 0.3]
  xyz: [1.3, -0.6, 0.894]
- name: clamp_2
  type: box
  size: [0.08, 0.08, 0.3]
  xyz: [1.3, 0.6, 0.894]
- name: pillar_1
  type: cylinder
  radius: 0.15
  length: 2.6
  xyz: [0.2, -1.5, 1.3]
- name: pillar_2
  type: cylinder
  radius: 0.15
  length: 2.6
  xyz: [0.2, 1.5, 1.3]
- name: pillar_3
  type: cylinder
  radius: 0.15
  length: 2.6
  xyz: [2.7, -1.5, 1.3]
- name: pillar_4
  type: cylinder
  radius: 0.15
  length: 2.6
  xyz: [2.7, 1.5, 1.3]
- name: fence_back
  type: box
  size: [0.05, 3.4, 2.0]
  xyz: [-1.4, 0, 1.0]
- name: floor
  type: box
  size: [5.0, 4.0, 0.02]
  xyz: [0.8, 0, -0.011]
home:
  joints_deg: [0, -20, 10, 0, 60, 0]
welds:
- name: stud_01
  tcp:
    xyz: [1.38, -0.45, 0.744]
    normal: [0, 0, 1]
    spin_deg: 90
- name: stud_02
  tcp:
    xyz: [1.38, 0.0, 0.744]
    normal: [0, 0, 1]
    spin_deg: 90
- name: stud_03
  tcp:
    xyz: [1.38, 0.45, 0.744]
    normal: [0, 0, 1]
    spin_deg: 90
- name: stud_04
  tcp:
    xyz: [1.6, 0.35, 0.844]
    normal: [0, 0, 1]
    spin_deg: 90
- name: stud_05
  tcp:
    xyz: [1.6, -0.35, 0.844]
    normal: [0, 0, 1]
    spin_deg: 90
- name: stud_06
  tcp:
    xyz: [1.8, -0.45, 0.744]
    normal: [0, 0, 1]
    spin_deg: 90
- name: stud_07
  tcp:
    xyz: [1.8, 0.45, 0.744]
    normal: [0, 0, 1]
    spin_deg: 90
- name: stud_08
  tcp:
    xyz: [1.7, 0.0, 0.744]
    normal: [0, 0, 1]
    spin_deg: 90
settings:
  N: 50
  clearance_m: 0.01
  approach_mm: 50
  energy_weights: [0.0, 1.0e-08]
  planner: {algorithm: RRTConnect, time_limit_s: 20.0, seed: 1, simplify: true}
  process: {weld_time_s: 0.8, fixed_time_s: 12.0, takt_s: 45.0}
