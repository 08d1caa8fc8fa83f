version: 1
author: llm
target:
  bddl: libero_90/KITCHEN_SCENE7_put_the_white_bowl_on_the_plate.bddl
  language: put the white bowl on the plate
  goal: null
grasp: pinch
control: top-down
subtasks:
- name: reach_bowl
  text: Move the gripper close to white_bowl_1 on microwave_1_top_side.
  goal: (Reach robot0_gripper white_bowl_1 ?d)
  init:
  - (Reach robot0_gripper white_bowl_1 ?r)
  start: reset
  horizon: 100
  params:
  - name: d
    low: 0.02
    high: 0.3
    easy: high
    sets: goal
    doc: goal distance tolerance between gripper and white bowl (m)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: start distance bound of the gripper from the white bowl (m)
  ladder:
  - d: 0.25
    r: 0.05
  - d: 0.18
    r: 0.1
  - d: 0.12
    r: 0.2
  - d: 0.08
    r: 0.35
  - d: 0.05
    r: 0.5
  - d: 0.03
    r: 0.75
  - d: 0.02
    r: 1.0
- name: grasp_bowl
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
    low: 0.03
    high: 1.0
    easy: low
    sets: init
    doc: start distance bound of the gripper from the white bowl (m)
  ladder:
  - a: 0.2
    r: 0.03
  - a: 0.35
    r: 0.05
  - a: 0.5
    r: 0.1
  - a: 0.65
    r: 0.2
  - a: 0.8
    r: 0.4
  - a: 0.9
    r: 0.7
  - a: 1.0
    r: 1.0
- name: lift_bowl
  text: Lift white_bowl_1 off microwave_1_top_side.
  goal: (Lift white_bowl_1 microwave_1_top_side ?h)
  init:
  - (Grasp white_bowl_1)
  start: previous
  horizon: 80
  hold: 10
  params:
  - name: h
    low: -0.02
    high: 0.05
    easy: low
    sets: goal
    doc: height of the bowl bottom above the microwave top (m)
  ladder:
  - h: -0.01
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
  horizon: 150
  params:
  - name: d
    low: 0.02
    high: 0.3
    easy: high
    sets: goal
    doc: xy tolerance of the held bowl from the plate center region (m)
  - name: z
    low: 0.15
    high: 0.5
    easy: high
    sets: goal
    doc: 3-D tolerance of the held bowl from the plate center region (m)
  - name: r
    low: 0.08
    high: 1.0
    easy: low
    sets: init
    doc: start distance bound of the held bowl from the plate center region (m)
  ladder:
  - d: 0.3
    r: 0.08
    z: 0.5
  - d: 0.2
    r: 0.15
    z: 0.4
  - d: 0.12
    r: 0.25
    z: 0.3
  - d: 0.08
    r: 0.4
    z: 0.25
  - d: 0.05
    r: 0.6
    z: 0.2
  - d: 0.03
    r: 0.8
    z: 0.17
  - d: 0.02
    r: 1.0
    z: 0.15
- name: lower_bowl_to_plate
  text: Lower the held white_bowl_1 down close to plate_1.
  goal: "(And\n  (Align white_bowl_1 plate_1_center_region ?d)\n  (Proximity white_bowl_1 plate_1_center_region\
    \ ?z))"
  init:
  - (Proximity white_bowl_1 plate_1_center_region ?r)
  start: previous
  horizon: 100
  params:
  - name: d
    low: 0.02
    high: 0.15
    easy: high
    sets: goal
    doc: xy tolerance of the held bowl from the plate center region (m)
  - name: z
    low: 0.03
    high: 0.2
    easy: high
    sets: goal
    doc: 3-D tolerance of the held bowl from the plate center region (m)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: start distance bound of the held bowl from the plate center region (m)
  ladder:
  - d: 0.12
    r: 0.05
    z: 0.18
  - d: 0.09
    r: 0.1
    z: 0.14
  - d: 0.07
    r: 0.15
    z: 0.11
  - d: 0.05
    r: 0.25
    z: 0.08
  - d: 0.04
    r: 0.4
    z: 0.06
  - d: 0.03
    r: 0.7
    z: 0.045
  - d: 0.02
    r: 1.0
    z: 0.03
- name: release_bowl_on_plate
  text: Release white_bowl_1 so that it rests on plate_1.
  goal: (And (On white_bowl_1 plate_1) (Not (Contact white_bowl_1)))
  init:
  - (Proximity white_bowl_1 plate_1_center_region ?r)
  start: previous
  horizon: 60
  params:
  - name: r
    low: 0.03
    high: 1.0
    easy: low
    sets: init
    doc: start distance bound of the held bowl from the plate center region (m)
  ladder:
  - r: 0.03
  - r: 0.05
  - r: 0.1
  - r: 0.2
  - r: 0.4
  - r: 0.7
  - r: 1.0
