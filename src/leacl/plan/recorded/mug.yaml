version: 1
author: llm
target:
  bddl: libero_10/KITCHEN_SCENE6_put_the_yellow_and_white_mug_in_the_microwave_and_close_it.bddl
  language: put the yellow and white mug in the microwave and close it
  goal: null
grasp: pinch
control: top-down
subtasks:
- name: reach_mug_handle
  text: Move the gripper close to white_yellow_mug_1_handle_region.
  goal: (Reach robot0_gripper white_yellow_mug_1_handle_region ?d)
  init:
  - (Reach robot0_gripper white_yellow_mug_1_handle_region ?r)
  start: reset
  horizon: 100
  params:
  - name: d
    low: 0.02
    high: 0.3
    easy: high
    sets: goal
    doc: goal distance tolerance between gripper and mug handle (m)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: maximum start distance of the gripper from the mug handle (m)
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
- name: grasp_mug_handle
  text: Grasp white_yellow_mug_1 at white_yellow_mug_1_handle_region.
  goal: (Grasp white_yellow_mug_1_handle_region ?a)
  init:
  - (Reach robot0_gripper white_yellow_mug_1_handle_region ?r)
  start: previous
  horizon: 100
  params:
  - name: a
    low: 0.1
    high: 1.0
    easy: low
    sets: goal
    doc: required gripper closure on the mug handle (fraction, 1 = real grasp)
  - name: r
    low: 0.03
    high: 1.0
    easy: low
    sets: init
    doc: maximum start distance of the gripper from the mug handle (m)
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
- name: lift_mug
  text: Lift white_yellow_mug_1 off kitchen_table.
  goal: (Lift white_yellow_mug_1 kitchen_table ?h)
  init:
  - (Grasp white_yellow_mug_1_handle_region)
  start: previous
  horizon: 100
  hold: 10
  params:
  - name: h
    low: 0.0
    high: 0.12
    easy: low
    sets: goal
    doc: height of the mug's bottom above the table top (m)
  ladder:
  - h: 0.0
  - h: 0.015
  - h: 0.03
  - h: 0.045
  - h: 0.06
  - h: 0.08
- name: carry_mug_into_microwave
  text: Carry white_yellow_mug_1 into microwave_1_heating_region while holding it.
  goal: (Proximity white_yellow_mug_1 microwave_1_heating_region ?d)
  init:
  - (Open microwave_1)
  - (Proximity white_yellow_mug_1 microwave_1_heating_region ?r)
  start: previous
  horizon: 200
  params:
  - name: d
    low: 0.0
    high: 0.2
    easy: high
    sets: goal
    doc: 3-D distance tolerance of the held mug from the microwave's heating region (m)
  - name: r
    low: 0.15
    high: 1.0
    easy: low
    sets: init
    doc: maximum start distance of the held mug from the microwave's heating region (m)
  ladder:
  - d: 0.15
    r: 0.2
  - d: 0.12
    r: 0.25
  - d: 0.09
    r: 0.3
  - d: 0.06
    r: 0.4
  - d: 0.04
    r: 0.55
  - d: 0.02
    r: 0.75
  - d: 0.0
    r: 1.0
- name: release_mug_in_microwave
  text: Let go of white_yellow_mug_1 so that it stays inside microwave_1_heating_region.
  goal: (PlaceIn white_yellow_mug_1 microwave_1_heating_region)
  init:
  - (Open microwave_1)
  start: previous
  horizon: 60
  params: []
  ladder: []
- name: retract_gripper_from_microwave
  text: Move the gripper out of microwave_1_heating_region.
  goal: "(And\n  (GripperOut microwave_1_heating_region)\n  (In white_yellow_mug_1 microwave_1_heating_region))"
  init:
  - (Open microwave_1)
  - (In white_yellow_mug_1 microwave_1_heating_region)
  start: previous
  horizon: 80
  params: []
  ladder: []
- name: reach_microwave_door
  text: Move the gripper close to microwave_1_handle_region.
  goal: (Reach robot0_gripper microwave_1_handle_region ?d)
  init:
  - (Open microwave_1)
  - (In white_yellow_mug_1 microwave_1_heating_region)
  - (Reach robot0_gripper microwave_1_handle_region ?r)
  start: previous
  horizon: 120
  params:
  - name: d
    low: 0.03
    high: 0.3
    easy: high
    sets: goal
    doc: goal distance tolerance between gripper and microwave door handle (m)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: maximum start distance of the gripper from the microwave door handle (m)
  ladder:
  - d: 0.1
    r: 0.12
  - d: 0.08
    r: 0.18
  - d: 0.065
    r: 0.27
  - d: 0.05
    r: 0.4
  - d: 0.04
    r: 0.55
  - d: 0.035
    r: 0.75
  - d: 0.03
    r: 1.0
- name: close_microwave
  text: Push the door so that microwave_1 is closed.
  goal: (And (Close microwave_1 ?f) (In white_yellow_mug_1 microwave_1_heating_region))
  init:
  - (In white_yellow_mug_1 microwave_1_heating_region)
  - (Reach robot0_gripper microwave_1_handle_region ?r)
  start: previous
  horizon: 200
  params:
  - name: f
    low: 0.1
    high: 1.0
    easy: low
    sets: goal
    doc: fraction of the way from the open threshold back to closed the microwave door must swing (fraction)
  - name: r
    low: 0.03
    high: 1.0
    easy: low
    sets: init
    doc: maximum start distance of the gripper from the microwave door handle (m)
  ladder:
  - f: 0.1
    r: 0.03
  - f: 0.25
    r: 0.05
  - f: 0.4
    r: 0.1
  - f: 0.55
    r: 0.2
  - f: 0.7
    r: 0.35
  - f: 0.85
    r: 0.6
  - f: 1.0
    r: 1.0
