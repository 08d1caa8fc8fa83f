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
    low: 0.01
    high: 0.3
    easy: high
    sets: goal
    doc: how close the gripper must get to the mug's handle (m)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: how far from the mug's handle the gripper may start (m)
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
    doc: required gripper closure on the mug's handle (fraction, 1 = real grasp)
  - name: r
    low: 0.02
    high: 0.05
    easy: low
    sets: init
    doc: how far from the mug's handle the gripper may start (m)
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
- name: lift_mug
  text: Lift white_yellow_mug_1 off kitchen_table.
  goal: (Lift white_yellow_mug_1 kitchen_table ?h)
  init:
  - (Grasp white_yellow_mug_1_handle_region)
  start: previous
  horizon: 80
  hold: 10
  params:
  - name: h
    low: 0.0
    high: 0.15
    easy: low
    sets: goal
    doc: height of the mug's bottom above the table top (m)
  ladder:
  - h: 0.0
  - h: 0.02
  - h: 0.04
  - h: 0.06
  - h: 0.08
  - h: 0.1
- name: carry_mug_to_microwave
  text: Carry white_yellow_mug_1 until it is held close in front of microwave_1_heating_region.
  goal: (Proximity white_yellow_mug_1 microwave_1_heating_region ?z)
  init:
  - (Proximity white_yellow_mug_1 microwave_1_heating_region ?r)
  start: previous
  horizon: 160
  params:
  - name: z
    low: 0.1
    high: 0.5
    easy: high
    sets: goal
    doc: 3-D tolerance of the held mug from the microwave's heating region (m)
  - name: r
    low: 0.25
    high: 1.0
    easy: low
    sets: init
    doc: how far from the microwave's heating region the held mug may start (m)
  ladder:
  - r: 0.3
    z: 0.35
  - r: 0.4
    z: 0.3
  - r: 0.5
    z: 0.25
  - r: 0.65
    z: 0.2
  - r: 0.8
    z: 0.17
  - r: 1.0
    z: 0.15
- name: insert_mug_into_microwave
  text: Move the held white_yellow_mug_1 into microwave_1_heating_region.
  goal: (Proximity white_yellow_mug_1 microwave_1_heating_region ?z)
  init: []
  start: previous
  horizon: 120
  params:
  - name: z
    low: 0.01
    high: 0.15
    easy: high
    sets: goal
    doc: 3-D tolerance of the held mug from the microwave's heating region (m)
  ladder:
  - z: 0.12
  - z: 0.09
  - z: 0.06
  - z: 0.04
  - z: 0.025
  - z: 0.01
- name: release_mug_in_microwave
  text: Open the gripper so that white_yellow_mug_1 stays inside microwave_1_heating_region.
  goal: (PlaceIn white_yellow_mug_1 microwave_1_heating_region)
  init: []
  start: previous
  horizon: 60
  params: []
  ladder: []
- name: retreat_gripper_from_microwave
  text: Move the gripper out of microwave_1_heating_region.
  goal: "(And\n  (GripperOut microwave_1_heating_region)\n  (In white_yellow_mug_1 microwave_1_heating_region))"
  init:
  - (In white_yellow_mug_1 microwave_1_heating_region)
  start: previous
  horizon: 60
  params: []
  ladder: []
- name: reach_microwave_door
  text: Move the gripper close to microwave_1_handle_region.
  goal: (Reach robot0_gripper microwave_1_handle_region ?d)
  init:
  - (In white_yellow_mug_1 microwave_1_heating_region)
  - (Reach robot0_gripper microwave_1_handle_region ?r)
  start: previous
  horizon: 100
  params:
  - name: d
    low: 0.01
    high: 0.3
    easy: high
    sets: goal
    doc: how close the gripper must get to the microwave door handle (m)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: how far from the microwave door handle the gripper may start (m)
  ladder:
  - d: 0.2
    r: 0.25
  - d: 0.15
    r: 0.3
  - d: 0.1
    r: 0.4
  - d: 0.07
    r: 0.55
  - d: 0.05
    r: 0.75
  - d: 0.03
    r: 1.0
- name: close_microwave
  text: Push the door of microwave_1 closed so that microwave_1 is closed.
  goal: (And (In white_yellow_mug_1 microwave_1_heating_region) (Close microwave_1 ?f))
  init:
  - (In white_yellow_mug_1 microwave_1_heating_region)
  - (Reach robot0_gripper microwave_1_handle_region ?r)
  start: previous
  horizon: 160
  params:
  - name: f
    low: 0.1
    high: 1.0
    easy: low
    sets: goal
    doc: how far the microwave door must swing back toward fully closed (fraction)
  - name: r
    low: 0.02
    high: 0.05
    easy: low
    sets: init
    doc: how far from the microwave door handle the gripper may start (m)
  ladder:
  - f: 0.1
    r: 0.02
  - f: 0.25
    r: 0.025
  - f: 0.4
    r: 0.03
  - f: 0.6
    r: 0.035
  - f: 0.8
    r: 0.04
  - f: 1.0
    r: 0.05
