version: 1
author: llm
target:
  bddl: libero_90/KITCHEN_SCENE1_open_the_bottom_drawer_of_the_cabinet.bddl
  language: open the bottom drawer of the cabinet
  goal: null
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
    low: 0.01
    high: 0.3
    easy: high
    sets: goal
    doc: how close the gripper must get to the bottom handle (m)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: how far from the bottom handle the gripper may start (m)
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
- name: grasp_bottom_handle
  text: Grasp wooden_cabinet_1_bottom_handle with the gripper.
  goal: (Grasp wooden_cabinet_1_bottom_handle ?a)
  init:
  - (Reach robot0_gripper wooden_cabinet_1_bottom_handle ?r)
  start: previous
  horizon: 80
  params:
  - name: a
    low: 0.1
    high: 1.0
    easy: low
    sets: goal
    doc: required gripper closure on the bottom handle (fraction, 1 = real grasp)
  - name: r
    low: 0.02
    high: 0.05
    easy: low
    sets: init
    doc: how far from the bottom handle the gripper may start (m)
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
- name: pull_bottom_drawer_open
  text: Pull the bottom drawer of wooden_cabinet_1 open so that wooden_cabinet_1_bottom_region is open.
  goal: (Open wooden_cabinet_1_bottom_region ?f)
  init: []
  start: previous
  horizon: 160
  params:
  - name: f
    low: 0.1
    high: 1.0
    easy: low
    sets: goal
    doc: how far the bottom drawer must be pulled toward LIBERO's open threshold (fraction)
  ladder:
  - f: 0.1
  - f: 0.25
  - f: 0.4
  - f: 0.55
  - f: 0.7
  - f: 0.85
  - f: 1.0
