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
  text: Move the gripper close to white_bowl_1, which sits on microwave_1_top_side.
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
    doc: goal distance tolerance between gripper and white bowl (m)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: max start distance of the gripper from the white bowl (m)
  ladder:
  - d: 0.1
    r: 0.15
  - d: 0.08
    r: 0.2
  - d: 0.06
    r: 0.3
  - d: 0.05
    r: 0.4
  - d: 0.04
    r: 0.5
  - d: 0.03
    r: 0.65
  - d: 0.025
    r: 0.8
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
    low: 0.02
    high: 0.05
    easy: low
    sets: init
    doc: max start distance of the gripper from the white bowl (m)
  ladder:
  - a: 0.2
    r: 0.02
  - a: 0.35
    r: 0.025
  - a: 0.5
    r: 0.03
  - a: 0.65
    r: 0.035
  - a: 0.8
    r: 0.04
  - a: 0.9
    r: 0.045
  - a: 1.0
    r: 0.05
- name: lift_bowl
  text: Lift white_bowl_1 up off microwave_1_top_side.
  goal: (Lift white_bowl_1 microwave_1_top_side ?h)
  init:
  - (Grasp white_bowl_1)
  start: previous
  horizon: 80
  hold: 10
  params:
  - name: h
    low: 0.0
    high: 0.15
    easy: low
    sets: goal
    doc: height of the bowl bottom above the microwave top (m)
  ladder:
  - h: 0.005
  - h: 0.01
  - h: 0.02
  - h: 0.03
  - h: 0.04
  - h: 0.05
- name: carry_bowl_over_plate
  text: Carry white_bowl_1 until it is held just above plate_1.
  goal: (And (Align white_bowl_1 plate_1 ?d) (Proximity white_bowl_1 plate_1 ?z))
  init:
  - (Proximity white_bowl_1 plate_1 ?r)
  start: previous
  horizon: 160
  params:
  - name: d
    low: 0.01
    high: 0.3
    easy: high
    sets: goal
    doc: xy tolerance of the held bowl over the plate (m)
  - name: z
    low: 0.05
    high: 0.4
    easy: high
    sets: goal
    doc: 3-D distance tolerance of the held bowl from the plate (m)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: max start distance of the held bowl from the plate (m)
  ladder:
  - d: 0.15
    r: 0.1
    z: 0.3
  - d: 0.12
    r: 0.15
    z: 0.25
  - d: 0.09
    r: 0.25
    z: 0.2
  - d: 0.07
    r: 0.35
    z: 0.17
  - d: 0.05
    r: 0.5
    z: 0.14
  - d: 0.035
    r: 0.65
    z: 0.12
  - d: 0.025
    r: 0.8
    z: 0.11
  - d: 0.02
    r: 1.0
    z: 0.1
- name: place_bowl_on_plate
  text: Lower white_bowl_1 onto plate_1 so that it rests on plate_1.
  goal: (On white_bowl_1 plate_1)
  init:
  - (Proximity white_bowl_1 plate_1 ?r)
  start: previous
  horizon: 100
  params:
  - name: r
    low: 0.02
    high: 0.1
    easy: low
    sets: init
    doc: max start distance of the held bowl from the plate (m)
  ladder:
  - r: 0.02
  - r: 0.035
  - r: 0.05
  - r: 0.065
  - r: 0.08
  - r: 0.1
