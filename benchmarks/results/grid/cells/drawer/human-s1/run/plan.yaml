version: 1
author: team
target:
  bddl: libero_90/KITCHEN_SCENE1_open_the_bottom_drawer_of_the_cabinet.bddl
  language: open the bottom drawer of the cabinet
  goal: null
subtasks:
- name: reach_handle
  text: move the gripper to the handle of the bottom drawer
  goal: (Reach robot0_gripper wooden_cabinet_1_bottom_handle ?d)
  init:
  - (Reach robot0_gripper wooden_cabinet_1_bottom_handle ?r)
  start: reset
  horizon: 100
  params:
  - name: d
    low: 0.0
    high: 0.3
    easy: high
    sets: goal
    doc: reach tolerance (m)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: start distance from the handle (m)
  ladder:
  - d: 0.3
    r: 0.1
  - d: 0.2
    r: 0.2
  - d: 0.15
    r: 0.3
  - d: 0.1
    r: 0.5
  - d: 0.05
    r: 0.7
  - d: 0.02
    r: 1.0
- name: open_drawer
  text: pull the bottom drawer open
  goal: (Open wooden_cabinet_1_bottom_region ?f)
  init: []
  start: previous
  horizon: 150
  params:
  - name: f
    low: 0.1
    high: 1.0
    easy: low
    sets: goal
    doc: fraction of LIBERO's open threshold
  ladder:
  - f: 0.1
  - f: 0.3
  - f: 0.5
  - f: 0.7
  - f: 0.85
  - f: 1.0
