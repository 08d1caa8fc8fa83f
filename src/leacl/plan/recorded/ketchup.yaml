version: 1
author: llm
target:
  bddl: libero_90/LIVING_ROOM_SCENE1_pick_up_the_ketchup_and_put_it_in_the_basket.bddl
  language: pick up the ketchup and put it in the basket
  goal: null
grasp: pinch
control: top-down
subtasks:
- name: reach_ketchup
  text: Move the gripper close to ketchup_1_grasp_region, the grasp region of ketchup_1.
  goal: (Reach robot0_gripper ketchup_1_grasp_region ?d)
  init:
  - (Reach robot0_gripper ketchup_1_grasp_region ?r)
  start: reset
  horizon: 100
  params:
  - name: d
    low: 0.01
    high: 0.3
    easy: high
    sets: goal
    doc: goal distance tolerance between gripper and ketchup grasp region (m)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: max start distance of the gripper from the ketchup grasp region (m)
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
- name: grasp_ketchup
  text: Grasp ketchup_1 at ketchup_1_grasp_region with the gripper.
  goal: (Grasp ketchup_1_grasp_region ?a)
  init:
  - (Reach robot0_gripper ketchup_1_grasp_region ?r)
  start: previous
  horizon: 80
  params:
  - name: a
    low: 0.1
    high: 1.0
    easy: low
    sets: goal
    doc: required gripper closure on the ketchup grasp region (fraction, 1 = real grasp)
  - name: r
    low: 0.02
    high: 0.05
    easy: low
    sets: init
    doc: max start distance of the gripper from the ketchup grasp region (m)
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
- name: lift_ketchup
  text: Lift ketchup_1 up off living_room_table.
  goal: (Lift ketchup_1 living_room_table ?h)
  init:
  - (Grasp ketchup_1_grasp_region)
  start: previous
  horizon: 80
  hold: 10
  params:
  - name: h
    low: 0.0
    high: 0.2
    easy: low
    sets: goal
    doc: height of the ketchup bottom above the table top (m)
  ladder:
  - h: 0.005
  - h: 0.01
  - h: 0.02
  - h: 0.035
  - h: 0.05
  - h: 0.065
  - h: 0.08
- name: carry_ketchup_over_basket
  text: Carry ketchup_1 until it is held just above basket_1_contain_region.
  goal: "(And\n  (Align ketchup_1 basket_1_contain_region ?d)\n  (Proximity ketchup_1 basket_1_contain_region\
    \ ?z))"
  init:
  - (Proximity ketchup_1 basket_1_contain_region ?r)
  start: previous
  horizon: 160
  params:
  - name: d
    low: 0.01
    high: 0.3
    easy: high
    sets: goal
    doc: xy tolerance of the held ketchup over the basket contain region (m)
  - name: z
    low: 0.05
    high: 0.4
    easy: high
    sets: goal
    doc: 3-D distance tolerance of the held ketchup from the basket contain region (m)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: max start distance of the held ketchup from the basket contain region (m)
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
- name: place_ketchup_in_basket
  text: Lower ketchup_1 into basket_1_contain_region and let go of it.
  goal: (PlaceIn ketchup_1 basket_1_contain_region)
  init:
  - (Proximity ketchup_1 basket_1_contain_region ?r)
  start: previous
  horizon: 100
  params:
  - name: r
    low: 0.02
    high: 0.1
    easy: low
    sets: init
    doc: max start distance of the held ketchup from the basket contain region (m)
  ladder:
  - r: 0.02
  - r: 0.035
  - r: 0.05
  - r: 0.065
  - r: 0.08
  - r: 0.1
