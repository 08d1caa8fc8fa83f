version: 1
author: llm
target:
  bddl: libero_90/KITCHEN_SCENE7_put_the_white_bowl_on_the_plate.bddl
  language: put the white bowl on the plate
  goal: null
grasp: pinch
control: top-down
subtasks:
- name: reach_white_bowl
  text: Move the gripper close to white_bowl_1 on top of microwave_1.
  goal: (Reach robot0_gripper white_bowl_1 ?d)
  init:
  - (Reach robot0_gripper white_bowl_1 ?r)
  start: reset
  horizon: 100
  params:
  - name: d
    low: 0.01
    high: 0.3
    easy: high
    sets: goal
    doc: how close the gripper must get to the white bowl (m)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: how far from the white bowl the gripper may start (m)
  ladder:
  - d: 0.2
    r: 0.25
  - d: 0.15
    r: 0.3
  - d: 0.1
    r: 0.4
  - d: 0.07
    r: 0.55
  - d: 0.04
    r: 0.75
  - d: 0.02
    r: 1.0
- name: grasp_white_bowl
  text: Grasp white_bowl_1 with the gripper.
  goal: (Grasp white_bowl_1 ?a)
  init:
  - (Reach robot0_gripper white_bowl_1 ?r)
  start: previous
  horizon: 80
  params:
  - name: a
    low: 0.1
    high: 1.0
    easy: low
    sets: goal
    doc: required gripper closure on the white bowl (fraction, 1 = real grasp)
  - name: r
    low: 0.02
    high: 0.05
    easy: low
    sets: init
    doc: how far from the white bowl the gripper may start (m)
  ladder:
  - a: 0.2
    r: 0.02
  - a: 0.4
    r: 0.025
  - a: 0.6
    r: 0.03
  - a: 0.8
    r: 0.04
  - a: 1.0
    r: 0.05
- name: lift_white_bowl
  text: Lift white_bowl_1 off microwave_1_top_side.
  goal: (Lift white_bowl_1 microwave_1_top_side ?h)
  init:
  - (Grasp white_bowl_1)
  start: previous
  horizon: 80
  hold: 10
  params:
  - name: h
    low: 0.0
    high: 0.1
    easy: low
    sets: goal
    doc: height of the bowl's bottom above the microwave top (m)
  ladder:
  - h: 0.0
  - h: 0.01
  - h: 0.02
  - h: 0.03
  - h: 0.04
  - h: 0.05
- name: carry_bowl_over_plate
  text: Carry white_bowl_1 until it is held above plate_1_center_region.
  goal: "(And\n  (Align white_bowl_1 plate_1_center_region ?d)\n  (Proximity white_bowl_1 plate_1_center_region\
    \ ?z))"
  init:
  - (Proximity white_bowl_1 plate_1_center_region ?r)
  start: previous
  horizon: 160
  params:
  - name: d
    low: 0.01
    high: 0.3
    easy: high
    sets: goal
    doc: xy tolerance of the held bowl from the plate centre (m)
  - name: z
    low: 0.1
    high: 0.5
    easy: high
    sets: goal
    doc: 3-D tolerance of the held bowl from the plate centre (m)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: how far from the plate centre the held bowl may start (m)
  ladder:
  - d: 0.2
    r: 0.2
    z: 0.35
  - d: 0.15
    r: 0.3
    z: 0.3
  - d: 0.1
    r: 0.4
    z: 0.25
  - d: 0.07
    r: 0.55
    z: 0.2
  - d: 0.04
    r: 0.75
    z: 0.17
  - d: 0.02
    r: 1.0
    z: 0.15
- name: lower_bowl_to_plate
  text: Lower white_bowl_1 until it is just above plate_1.
  goal: "(And\n  (Align white_bowl_1 plate_1_center_region ?d)\n  (Proximity white_bowl_1 plate_1_center_region\
    \ ?z))"
  init:
  - (Proximity white_bowl_1 plate_1_center_region ?r)
  start: previous
  horizon: 100
  params:
  - name: d
    low: 0.01
    high: 0.15
    easy: high
    sets: goal
    doc: xy tolerance of the held bowl from the plate centre (m)
  - name: z
    low: 0.02
    high: 0.2
    easy: high
    sets: goal
    doc: 3-D tolerance of the held bowl from the plate centre (m)
  - name: r
    low: 0.04
    high: 0.2
    easy: low
    sets: init
    doc: how far from the plate centre the held bowl may start (m)
  ladder:
  - d: 0.1
    r: 0.06
    z: 0.12
  - d: 0.08
    r: 0.08
    z: 0.1
  - d: 0.06
    r: 0.1
    z: 0.08
  - d: 0.04
    r: 0.12
    z: 0.06
  - d: 0.02
    r: 0.15
    z: 0.04
- name: release_bowl_on_plate
  text: Open the gripper so that white_bowl_1 rests on plate_1.
  goal: (And (On white_bowl_1 plate_1) (Not (Contact white_bowl_1)))
  init:
  - (Proximity white_bowl_1 plate_1_center_region ?r)
  start: previous
  horizon: 60
  params:
  - name: r
    low: 0.02
    high: 0.06
    easy: low
    sets: init
    doc: how far from the plate centre the held bowl may start before release (m)
  ladder:
  - r: 0.02
  - r: 0.025
  - r: 0.03
  - r: 0.035
  - r: 0.04
