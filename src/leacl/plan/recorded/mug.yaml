version: 1
author: llm
target:
  bddl: libero_10/KITCHEN_SCENE6_put_the_yellow_and_white_mug_in_the_microwave_and_close_it.bddl
  language: put the yellow and white mug in the microwave and close it
  goal: null
grasp: pinch
control: top-down
subtasks:
- name: reach_mug
  text: Move the gripper close to white_yellow_mug_1 on kitchen_table_white_yellow_mug_init_region.
  goal: (Reach robot0_gripper white_yellow_mug_1 ?d)
  init:
  - (Reach robot0_gripper white_yellow_mug_1 ?r)
  start: reset
  horizon: 100
  params:
  - name: d
    low: 0.01
    high: 0.3
    easy: high
    sets: goal
    doc: goal distance tolerance between gripper and white-yellow mug (m)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: max start distance of the gripper from the white-yellow mug (m)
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
- name: grasp_mug
  text: Grasp white_yellow_mug_1 with the gripper.
  goal: (Grasp white_yellow_mug_1 ?a)
  init:
  - (Reach robot0_gripper white_yellow_mug_1 ?r)
  start: previous
  horizon: 80
  params:
  - name: a
    low: 0.1
    high: 1.0
    easy: low
    sets: goal
    doc: required gripper closure on the white-yellow mug (fraction, 1 = real grasp)
  - name: r
    low: 0.03
    high: 0.1
    easy: low
    sets: init
    doc: max start distance of the gripper from the white-yellow mug (m)
  ladder:
  - a: 0.2
    r: 0.03
  - a: 0.35
    r: 0.04
  - a: 0.5
    r: 0.05
  - a: 0.65
    r: 0.06
  - a: 0.8
    r: 0.07
  - a: 0.9
    r: 0.085
  - a: 1.0
    r: 0.1
- name: lift_mug
  text: Lift white_yellow_mug_1 up off kitchen_table.
  goal: (Lift white_yellow_mug_1 kitchen_table ?h)
  init:
  - (Grasp white_yellow_mug_1)
  start: previous
  horizon: 80
  hold: 10
  params:
  - name: h
    low: 0.0
    high: 0.2
    easy: low
    sets: goal
    doc: height of the mug bottom above the table top (m)
  ladder:
  - h: 0.005
  - h: 0.01
  - h: 0.02
  - h: 0.035
  - h: 0.05
  - h: 0.065
  - h: 0.08
- name: carry_mug_into_microwave
  text: Carry white_yellow_mug_1 until it is held inside microwave_1_heating_region.
  goal: (Proximity white_yellow_mug_1 microwave_1_heating_region ?d)
  init:
  - (Open microwave_1)
  - (Proximity white_yellow_mug_1 microwave_1_heating_region ?r)
  start: previous
  horizon: 200
  params:
  - name: d
    low: 0.01
    high: 0.3
    easy: high
    sets: goal
    doc: 3-D distance tolerance of the held mug from the microwave heating region (m)
  - name: r
    low: 0.1
    high: 1.0
    easy: low
    sets: init
    doc: max start distance of the held mug from the microwave heating region (m)
  ladder:
  - d: 0.2
    r: 0.25
  - d: 0.15
    r: 0.3
  - d: 0.11
    r: 0.38
  - d: 0.08
    r: 0.46
  - d: 0.06
    r: 0.55
  - d: 0.045
    r: 0.65
  - d: 0.03
    r: 0.8
  - d: 0.02
    r: 1.0
- name: release_mug_in_microwave
  text: Release white_yellow_mug_1 so that it stays in microwave_1_heating_region.
  goal: (PlaceIn white_yellow_mug_1 microwave_1_heating_region)
  init:
  - (Open microwave_1)
  start: previous
  horizon: 80
  params: []
  ladder: []
- name: retract_gripper
  text: Move the gripper back out of microwave_1_heating_region, leaving white_yellow_mug_1 inside.
  goal: "(And\n  (GripperOut microwave_1_heating_region)\n  (PlaceIn white_yellow_mug_1 microwave_1_heating_region))"
  init:
  - (Open microwave_1)
  - (In white_yellow_mug_1 microwave_1_heating_region)
  start: previous
  horizon: 60
  params: []
  ladder: []
- name: reach_microwave_door
  text: Move the gripper close to microwave_1_handle_region, the door handle of microwave_1.
  goal: (Reach robot0_gripper microwave_1_handle_region ?d)
  init:
  - (Open microwave_1)
  - (In white_yellow_mug_1 microwave_1_heating_region)
  - (Reach robot0_gripper microwave_1_handle_region ?r)
  start: previous
  horizon: 120
  params:
  - name: d
    low: 0.01
    high: 0.3
    easy: high
    sets: goal
    doc: goal distance tolerance between gripper and microwave door handle (m)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: max start distance of the gripper from the microwave door handle (m)
  ladder:
  - d: 0.12
    r: 0.15
  - d: 0.1
    r: 0.2
  - d: 0.08
    r: 0.3
  - d: 0.065
    r: 0.4
  - d: 0.05
    r: 0.5
  - d: 0.04
    r: 0.65
  - d: 0.035
    r: 0.8
  - d: 0.03
    r: 1.0
- name: close_microwave_partly
  text: Push the door of microwave_1 about halfway closed.
  goal: (Close microwave_1 ?f)
  init:
  - (Open microwave_1)
  - (In white_yellow_mug_1 microwave_1_heating_region)
  - (Reach robot0_gripper microwave_1_handle_region ?r)
  start: previous
  horizon: 120
  params:
  - name: f
    low: 0.02
    high: 0.5
    easy: low
    sets: goal
    doc: how far the microwave door must be pushed back toward closed (fraction)
  - name: r
    low: 0.02
    high: 0.05
    easy: low
    sets: init
    doc: max start distance of the gripper from the microwave door handle (m)
  ladder:
  - f: 0.05
    r: 0.02
  - f: 0.1
    r: 0.025
  - f: 0.15
    r: 0.03
  - f: 0.22
    r: 0.035
  - f: 0.3
    r: 0.04
  - f: 0.4
    r: 0.045
  - f: 0.5
    r: 0.05
- name: close_microwave
  text: Push the door of microwave_1 until microwave_1 is fully closed with white_yellow_mug_1 in microwave_1_heating_region.
  goal: (And (In white_yellow_mug_1 microwave_1_heating_region) (Close microwave_1 ?f))
  init:
  - (In white_yellow_mug_1 microwave_1_heating_region)
  start: previous
  horizon: 120
  params:
  - name: f
    low: 0.5
    high: 1.0
    easy: low
    sets: goal
    doc: how far the microwave door must be pushed back toward closed (fraction, 1 = fully closed)
  ladder:
  - f: 0.6
  - f: 0.7
  - f: 0.8
  - f: 0.88
  - f: 0.95
  - f: 1.0
