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
    doc: maximum start distance of the gripper from the white bowl (m)
  ladder:
  - d: 0.08
    r: 0.1
  - d: 0.06
    r: 0.15
  - d: 0.05
    r: 0.25
  - d: 0.04
    r: 0.4
  - d: 0.03
    r: 0.55
  - d: 0.025
    r: 0.75
  - d: 0.02
    r: 1.0
- name: grasp_bowl
  text: Grasp white_bowl_1 with the gripper.
  goal: (Grasp white_bowl_1 ?a)
  init:
  - (Reach robot0_gripper white_bowl_1 ?r)
  start: previous
  horizon: 100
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
    doc: maximum start distance of the gripper from the white bowl (m)
  ladder:
  - a: 0.1
    r: 0.03
  - a: 0.25
    r: 0.05
  - a: 0.4
    r: 0.1
  - a: 0.55
    r: 0.2
  - a: 0.7
    r: 0.35
  - a: 0.85
    r: 0.6
  - a: 1.0
    r: 1.0
- name: lift_bowl
  text: Lift white_bowl_1 off microwave_1_top_side.
  goal: (Lift white_bowl_1 microwave_1_top_side ?h)
  init:
  - (Grasp white_bowl_1)
  start: previous
  horizon: 100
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
  text: Carry white_bowl_1 until it is held just above plate_1.
  goal: (And (Align white_bowl_1 plate_1 ?d) (Proximity white_bowl_1 plate_1 ?z))
  init:
  - (Proximity white_bowl_1 plate_1 ?r)
  start: previous
  horizon: 200
  params:
  - name: d
    low: 0.02
    high: 0.2
    easy: high
    sets: goal
    doc: xy tolerance of the held bowl from the plate (m)
  - name: z
    low: 0.1
    high: 0.3
    easy: high
    sets: goal
    doc: 3-D distance tolerance of the held bowl from the plate (m)
  - name: r
    low: 0.1
    high: 1.0
    easy: low
    sets: init
    doc: maximum start distance of the held bowl from the plate (m)
  ladder:
  - d: 0.12
    r: 0.15
    z: 0.25
  - d: 0.1
    r: 0.2
    z: 0.22
  - d: 0.08
    r: 0.3
    z: 0.2
  - d: 0.06
    r: 0.4
    z: 0.17
  - d: 0.04
    r: 0.55
    z: 0.14
  - d: 0.03
    r: 0.75
    z: 0.12
  - d: 0.02
    r: 1.0
    z: 0.1
- name: lower_bowl_onto_plate
  text: Lower white_bowl_1 until it rests on plate_1.
  goal: (On white_bowl_1 plate_1)
  init:
  - (Proximity white_bowl_1 plate_1 ?r)
  start: previous
  horizon: 100
  params:
  - name: r
    low: 0.03
    high: 0.15
    easy: low
    sets: init
    doc: maximum start distance of the held bowl from the plate (m)
  ladder:
  - r: 0.03
  - r: 0.05
  - r: 0.07
  - r: 0.09
  - r: 0.12
  - r: 0.15
- name: release_bowl
  text: Open the gripper and let go of white_bowl_1 so it stays on plate_1.
  goal: (And (On white_bowl_1 plate_1) (Not (Contact white_bowl_1)))
  init:
  - (On white_bowl_1 plate_1)
  start: previous
  horizon: 60
  params: []
  ladder: []
