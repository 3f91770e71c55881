# The paper's Fig. 4 station with both of its robots: two ABB IRB 6640-185/2.80 with stud guns on either
# side of one car floor panel (the stud_welding cell, mirrored: the right robot stands 3.4 m from the left
# one, turned to face it). Each robot welds six studs; both work in the middle of the panel (stud_10 and
# stud_11 are 21 cm apart), so their envelopes overlap there. Both robots avoid: coordinated: each is
# planned, tuned and optimised against the cell only, then the coordination keeps them apart in time
# (make cell; results/fig4_cell/base/cell/).
name: fig4_cell
description: 'Two ABB IRB 6640-185/2.80 with stud guns welding one car floor panel from either side (after the paper''s Fig.
  4): left at the origin, right facing it 3.4 m away; both reach the middle of the panel, so their envelopes overlap there
  and the coordination keeps them apart in time.'
robots:
- name: left
  avoid: coordinated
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
  home:
    joints_deg: [0, -45, 20, 0, 70, 0]
  welds:
  - name: stud_07
    tcp:
      xyz: [1.55, -0.25, 0.624]
      normal: [0, 0, 1]
      spin_deg: 90
  - name: stud_10
    tcp:
      xyz: [1.7, -0.25, 0.624]
      normal: [0, 0, 1]
      spin_deg: 90
  - name: stud_01
    tcp:
      xyz: [1.4, -0.25, 0.624]
      normal: [0, 0, 1]
      spin_deg: 90
  - name: stud_04
    tcp:
      xyz: [1.4, 0.25, 0.624]
      normal: [0, 0, 1]
      spin_deg: 90
  - name: stud_06
    tcp:
      xyz: [1.55, 0.25, 0.624]
      normal: [0, 0, 1]
      spin_deg: 90
  - name: stud_05
    tcp:
      xyz: [1.35, 0.0, 0.9239999999999999]
      normal: [0, 0, 1]
      spin_deg: 90
- name: right
  avoid: coordinated
  robot:
    model: irb6640
    base:
      xyz: [3.4, 0, 0]
      rpy_deg: [0, 0, 180]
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
  home:
    joints_deg: [0, -45, 20, 0, 70, 0]
  welds:
  - name: stud_21
    tcp:
      xyz: [2.0, -0.25, 0.624]
      normal: [0, 0, 1]
      spin_deg: 90
  - name: stud_11
    tcp:
      xyz: [1.7, -0.46, 0.624]
      normal: [0, 0, 1]
      spin_deg: 90
  - name: stud_20
    tcp:
      xyz: [2.0, -0.67, 0.624]
      normal: [0, 0, 1]
      spin_deg: 90
  - name: stud_19
    tcp:
      xyz: [2.0, 0.67, 0.624]
      normal: [0, 0, 1]
      spin_deg: 90
  - name: stud_18
    tcp:
      xyz: [2.0, 0.25, 0.624]
      normal: [0, 0, 1]
      spin_deg: 90
  - name: stud_22
    tcp:
      xyz: [2.05, 0.0, 0.9239999999999999]
      normal: [0, 0, 1]
      spin_deg: 90
environment:
- name: fixture
  type: box
  size: [1.0, 1.7, 0.62]
  xyz: [1.7, 0, 0.31]
- name: floor_panel
  type: box
  size: [0.9, 1.6, 0.004]
  xyz: [1.7, 0, 0.622]
- name: tunnel
  type: box
  size: [0.9, 0.24, 0.3]
  xyz: [1.7, 0, 0.774]
- name: flange_front
  type: box
  size: [0.01, 1.6, 0.06]
  xyz: [1.245, 0, 0.654]
- name: flange_rear
  type: box
  size: [0.01, 1.6, 0.06]
  xyz: [2.155, 0, 0.654]
- name: flange_left
  type: box
  size: [0.9, 0.01, 0.06]
  xyz: [1.7, -0.805, 0.654]
- name: flange_right
  type: box
  size: [0.9, 0.01, 0.06]
  xyz: [1.7, 0.805, 0.654]
- name: clamp_1
  type: box
  size: [0.08, 0.08, 0.32]
  xyz: [1.45, -0.46, 0.784]
- name: clamp_1_finger
  type: box
  size: [0.16, 0.05, 0.05]
  xyz: [1.45, -0.46, 0.919]
- name: clamp_2
  type: box
  size: [0.08, 0.08, 0.32]
  xyz: [1.45, 0.46, 0.784]
- name: clamp_2_finger
  type: box
  size: [0.16, 0.05, 0.05]
  xyz: [1.45, 0.46, 0.919]
- name: clamp_3
  type: box
  size: [0.08, 0.08, 0.32]
  xyz: [1.95, -0.46, 0.784]
- name: clamp_3_finger
  type: box
  size: [0.16, 0.05, 0.05]
  xyz: [1.95, -0.46, 0.919]
- name: clamp_4
  type: box
  size: [0.08, 0.08, 0.32]
  xyz: [1.95, 0.46, 0.784]
- name: clamp_4_finger
  type: box
  size: [0.16, 0.05, 0.05]
  xyz: [1.95, 0.46, 0.919]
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
  xyz: [3.2, -1.5, 1.3]
- name: pillar_4
  type: cylinder
  radius: 0.15
  length: 2.6
  xyz: [3.2, 1.5, 1.3]
- name: fence_back
  type: box
  size: [0.05, 3.4, 2.0]
  xyz: [-1.4, 0, 1.0]
- name: floor
  type: box
  size: [7.0, 4.0, 0.02]
  xyz: [1.7, 0, -0.011]
- name: fence_front
  type: box
  size: [0.05, 3.4, 2.0]
  xyz: [4.8, 0, 1.0]
settings:
  N: 50
  clearance_m: 0.01
  approach_mm: 50
  energy_weights: [0.0, 1.0e-08]
  planner: {algorithm: RRTConnect, time_limit_s: 20.0, seed: 1, simplify: true}
  process: {weld_time_s: 0.8, fixed_time_s: 12.0, takt_s: 45.0}
