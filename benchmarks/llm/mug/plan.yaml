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
    doc: goal distance tolerance between gripper and mug handle region (m)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: start distance bound of the gripper from the mug handle region (m)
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
- name: grasp_mug_handle
  text: Grasp white_yellow_mug_1 at white_yellow_mug_1_handle_region.
  goal: (Grasp white_yellow_mug_1_handle_region ?a)
  init:
  - (Reach robot0_gripper white_yellow_mug_1_handle_region ?r)
  start: previous
  horizon: 80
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
    doc: start distance bound of the gripper from the mug handle region (m)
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
- name: lift_mug
  text: Lift white_yellow_mug_1 off the kitchen_table.
  goal: (Lift white_yellow_mug_1 kitchen_table ?h)
  init:
  - (Grasp white_yellow_mug_1_handle_region)
  start: previous
  horizon: 80
  hold: 10
  params:
  - name: h
    low: -0.01
    high: 0.1
    easy: low
    sets: goal
    doc: height of the mug bottom above the table top (m)
  ladder:
  - h: 0.0
  - h: 0.01
  - h: 0.02
  - h: 0.035
  - h: 0.05
  - h: 0.065
  - h: 0.08
  - h: 0.1
- name: carry_mug_to_microwave
  text: Carry white_yellow_mug_1 until it is held in front of and close to microwave_1_heating_region.
  goal: (Proximity white_yellow_mug_1 microwave_1_heating_region ?z)
  init:
  - (Proximity white_yellow_mug_1 microwave_1_heating_region ?r)
  start: previous
  horizon: 150
  params:
  - name: z
    low: 0.1
    high: 0.45
    easy: high
    sets: goal
    doc: 3-D tolerance of the held mug from the microwave heating region (m)
  - name: r
    low: 0.12
    high: 1.0
    easy: low
    sets: init
    doc: start distance bound of the held mug from the microwave heating region (m)
  ladder:
  - r: 0.12
    z: 0.4
  - r: 0.2
    z: 0.32
  - r: 0.3
    z: 0.25
  - r: 0.45
    z: 0.2
  - r: 0.6
    z: 0.16
  - r: 0.8
    z: 0.13
  - r: 1.0
    z: 0.1
- name: insert_mug_into_microwave
  text: Move the held white_yellow_mug_1 into microwave_1_heating_region.
  goal: "(And\n  (Align white_yellow_mug_1 microwave_1_heating_region ?d)\n  (Proximity white_yellow_mug_1\
    \ microwave_1_heating_region ?z))"
  init:
  - (Proximity white_yellow_mug_1 microwave_1_heating_region ?r)
  start: previous
  horizon: 120
  params:
  - name: d
    low: 0.01
    high: 0.1
    easy: high
    sets: goal
    doc: xy tolerance of the held mug from the microwave heating region (m)
  - name: z
    low: 0.01
    high: 0.12
    easy: high
    sets: goal
    doc: 3-D tolerance of the held mug from the microwave heating region (m)
  - name: r
    low: 0.03
    high: 1.0
    easy: low
    sets: init
    doc: start distance bound of the held mug from the microwave heating region (m)
  ladder:
  - d: 0.08
    r: 0.03
    z: 0.1
  - d: 0.06
    r: 0.06
    z: 0.08
  - d: 0.045
    r: 0.1
    z: 0.06
  - d: 0.03
    r: 0.2
    z: 0.04
  - d: 0.02
    r: 0.4
    z: 0.025
  - d: 0.015
    r: 0.7
    z: 0.015
  - d: 0.01
    r: 1.0
    z: 0.01
- name: release_mug_in_microwave
  text: Release white_yellow_mug_1 so that it stays in microwave_1_heating_region.
  goal: (PlaceIn white_yellow_mug_1 microwave_1_heating_region)
  init:
  - (Proximity white_yellow_mug_1 microwave_1_heating_region ?r)
  start: previous
  horizon: 60
  params:
  - name: r
    low: 0.02
    high: 1.0
    easy: low
    sets: init
    doc: start distance bound of the held mug from the microwave heating region (m)
  ladder:
  - r: 0.02
  - r: 0.04
  - r: 0.08
  - r: 0.15
  - r: 0.3
  - r: 0.6
  - r: 1.0
- name: retreat_gripper
  text: Move the gripper out of microwave_1_heating_region.
  goal: "(And\n  (GripperOut microwave_1_heating_region)\n  (In white_yellow_mug_1 microwave_1_heating_region))"
  init:
  - (In white_yellow_mug_1 microwave_1_heating_region)
  start: previous
  horizon: 60
  params: []
  ladder: []
- name: reach_microwave_handle
  text: Move the gripper close to microwave_1_handle_region.
  goal: (Reach robot0_gripper microwave_1_handle_region ?d)
  init:
  - (In white_yellow_mug_1 microwave_1_heating_region)
  - (Reach robot0_gripper microwave_1_handle_region ?r)
  start: previous
  horizon: 100
  params:
  - name: d
    low: 0.03
    high: 0.3
    easy: high
    sets: goal
    doc: goal distance tolerance between gripper and microwave handle region (m)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: start distance bound of the gripper from the microwave handle region (m)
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
  - d: 0.04
    r: 0.75
  - d: 0.03
    r: 1.0
- name: close_microwave
  text: Close microwave_1 by pushing its door shut.
  goal: (And (In white_yellow_mug_1 microwave_1_heating_region) (Close microwave_1 ?f))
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
    doc: fraction of the way from the open threshold back to closed for the microwave door
  - name: r
    low: 0.03
    high: 1.0
    easy: low
    sets: init
    doc: start distance bound of the gripper from the microwave handle region (m)
  ladder:
  - f: 0.1
    r: 0.03
  - f: 0.2
    r: 0.05
  - f: 0.35
    r: 0.1
  - f: 0.5
    r: 0.2
  - f: 0.65
    r: 0.35
  - f: 0.8
    r: 0.6
  - f: 1.0
    r: 1.0
