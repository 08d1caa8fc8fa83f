version: 1
author: llm
target:
  bddl: libero_90/KITCHEN_SCENE1_open_the_bottom_drawer_of_the_cabinet.bddl
  language: open the bottom drawer of the cabinet
  goal: (Reach robot0_gripper wooden_cabinet_1_bottom_handle 0.02)
subtasks:
- name: reach_bottom_handle
  text: Move the gripper close to wooden_cabinet_1_bottom_handle.
  goal: (Reach robot0_gripper wooden_cabinet_1_bottom_handle ?d)
  init:
  - (Reach robot0_gripper wooden_cabinet_1_bottom_handle ?r)
  start: reset
  horizon: 100
  params:
  - name: d
    low: 0.02
    high: 0.3
    easy: high
    sets: goal
    doc: goal distance tolerance between gripper and bottom handle (m)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: start distance bound of the gripper from the bottom handle (m)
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
