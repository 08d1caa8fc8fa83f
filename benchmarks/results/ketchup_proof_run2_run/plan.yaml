version: 1
author: team
target:
  bddl: libero_90/LIVING_ROOM_SCENE1_pick_up_the_ketchup_and_put_it_in_the_basket.bddl
  language: pick up the ketchup and put it in the basket
  goal: null
grasp: pinch
control: top-down
subtasks:
- name: reach_ketchup
  text: move the gripper to the ketchup bottle's neck
  goal: (Reach robot0_gripper ketchup_1_grasp_region ?d)
  init:
  - (Reach robot0_gripper ketchup_1_grasp_region ?r)
  start: reset
  horizon: 80
  params:
  - name: d
    low: 0.0
    high: 0.1
    easy: high
    sets: goal
    doc: reach tolerance (m)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: start distance (m)
  ladder:
  - d: 0.1
    r: 0.2
  - d: 0.05
    r: 0.3
  - d: 0.02
    r: 0.5
  - d: 0.0
    r: 0.7
  - d: 0.0
    r: 1.0
- name: grasp_ketchup
  text: close the fingers on the bottle's neck
  goal: (Grasp ketchup_1_grasp_region ?a)
  init:
  - (Reach robot0_gripper ketchup_1_grasp_region 0.05)
  start: previous
  horizon: 60
  hold: 5
  params:
  - name: a
    low: 0.5
    high: 1.0
    easy: low
    sets: goal
    doc: gripper closure (1 = both pads touch)
  ladder:
  - a: 0.6
  - a: 0.8
  - a: 0.95
  - a: 1.0
- name: lift_ketchup
  text: lift the bottle to the basket's rim
  goal: (Lift ketchup_1 basket_1 ?h)
  init:
  - (Grasp ketchup_1_grasp_region)
  start: previous
  horizon: 60
  hold: 10
  params:
  - name: h
    low: -0.1
    high: 0.03
    easy: low
    sets: goal
    doc: bottom above the basket's top (m)
  ladder:
  - h: -0.1
  - h: -0.05
  - h: 0.0
  - h: 0.03
- name: carry_ketchup
  text: carry the bottle low over the basket
  goal: (And (Align ketchup_1 basket_1_contain_region ?d) (Proximity ketchup_1 basket_1_contain_region
    ?z))
  init:
  - (Align ketchup_1 basket_1_contain_region ?r)
  start: previous
  horizon: 100
  params:
  - name: d
    low: 0.02
    high: 0.2
    easy: high
    sets: goal
    doc: xy tolerance (m)
  - name: z
    low: 0.1
    high: 0.35
    easy: high
    sets: goal
    doc: the bottle ends within this distance of the basket (m) so it is carried low
  - name: r
    low: 0.2
    high: 1.0
    easy: low
    sets: init
    doc: start within this xy distance (m)
  ladder:
  - d: 0.1
    z: 0.35
    r: 0.2
  - d: 0.05
    z: 0.25
    r: 0.3
  - d: 0.03
    z: 0.2
    r: 0.45
  - d: 0.03
    z: 0.2
    r: 1.0
- name: lower_ketchup
  text: lower the bottle towards the basket's inside
  goal: (Proximity ketchup_1 basket_1_contain_region ?z)
  init:
  - (Align ketchup_1 basket_1_contain_region 0.03)
  start: previous
  horizon: 60
  params:
  - name: z
    low: 0.03
    high: 0.3
    easy: high
    sets: goal
    doc: the bottle's origin ends within this distance of the basket's inside (m); carry_ketchup ends
      within 0.2
  ladder:
  - z: 0.17
  - z: 0.13
  - z: 0.1
  - z: 0.07
  - z: 0.05
- name: put_ketchup
  text: put the bottle in the basket
  goal: (In ketchup_1 basket_1_contain_region)
  init:
  - (Align ketchup_1 basket_1_contain_region 0.03)
  start: previous
  horizon: 60
  params: []
  ladder: []
