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
  text: Move the gripper close to ketchup_1_grasp_region.
  goal: (Reach robot0_gripper ketchup_1_grasp_region ?d)
  init:
  - (Reach robot0_gripper ketchup_1_grasp_region ?r)
  start: reset
  horizon: 100
  params:
  - name: d
    low: 0.02
    high: 0.3
    easy: high
    sets: goal
    doc: goal distance tolerance between gripper and ketchup grasp region (m)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: maximum start distance of the gripper from the ketchup grasp region (m)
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
- name: grasp_ketchup
  text: Grasp ketchup_1 at ketchup_1_grasp_region.
  goal: (Grasp ketchup_1_grasp_region ?a)
  init:
  - (Reach robot0_gripper ketchup_1_grasp_region ?r)
  start: previous
  horizon: 100
  params:
  - name: a
    low: 0.1
    high: 1.0
    easy: low
    sets: goal
    doc: required gripper closure on the ketchup grasp region (fraction, 1 = real grasp)
  - name: r
    low: 0.03
    high: 1.0
    easy: low
    sets: init
    doc: maximum start distance of the gripper from the ketchup grasp region (m)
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
- name: lift_ketchup
  text: Lift ketchup_1 off living_room_table.
  goal: (Lift ketchup_1 living_room_table ?h)
  init:
  - (Grasp ketchup_1_grasp_region)
  start: previous
  horizon: 100
  hold: 10
  params:
  - name: h
    low: 0.0
    high: 0.15
    easy: low
    sets: goal
    doc: height of the ketchup bottle's bottom above the table top (m)
  ladder:
  - h: 0.0
  - h: 0.02
  - h: 0.04
  - h: 0.06
  - h: 0.08
  - h: 0.1
- name: carry_ketchup_over_basket
  text: Carry ketchup_1 until it is held just above basket_1_contain_region.
  goal: "(And\n  (Align ketchup_1 basket_1_contain_region ?d)\n  (Proximity ketchup_1 basket_1_contain_region\
    \ ?z))"
  init:
  - (Proximity ketchup_1 basket_1_contain_region ?r)
  start: previous
  horizon: 200
  params:
  - name: d
    low: 0.01
    high: 0.2
    easy: high
    sets: goal
    doc: xy tolerance of the held ketchup from the basket's contain region (m)
  - name: z
    low: 0.08
    high: 0.3
    easy: high
    sets: goal
    doc: 3-D distance tolerance of the held ketchup from the basket's contain region (m)
  - name: r
    low: 0.2
    high: 1.0
    easy: low
    sets: init
    doc: maximum start distance of the held ketchup from the basket's contain region (m)
  ladder:
  - d: 0.12
    r: 0.2
    z: 0.25
  - d: 0.1
    r: 0.25
    z: 0.22
  - d: 0.08
    r: 0.3
    z: 0.19
  - d: 0.06
    r: 0.4
    z: 0.16
  - d: 0.04
    r: 0.55
    z: 0.13
  - d: 0.02
    r: 0.75
    z: 0.1
  - d: 0.01
    r: 1.0
    z: 0.08
- name: release_ketchup_in_basket
  text: Let go of ketchup_1 so that it ends inside basket_1_contain_region.
  goal: (PlaceIn ketchup_1 basket_1_contain_region)
  init:
  - (Align ketchup_1 basket_1_contain_region)
  - (Proximity ketchup_1 basket_1_contain_region ?r)
  start: previous
  horizon: 80
  params:
  - name: r
    low: 0.15
    high: 0.3
    easy: low
    sets: init
    doc: maximum start distance of the held ketchup from the basket's contain region (m)
  ladder:
  - r: 0.15
  - r: 0.18
  - r: 0.21
  - r: 0.24
  - r: 0.27
  - r: 0.3
