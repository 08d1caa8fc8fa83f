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
    doc: maximum start distance of the gripper from the bottom handle (m)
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
- name: grasp_bottom_handle
  text: Grasp wooden_cabinet_1_bottom_handle with the gripper.
  goal: (Grasp wooden_cabinet_1_bottom_handle ?a)
  init:
  - (Reach robot0_gripper wooden_cabinet_1_bottom_handle ?r)
  start: previous
  horizon: 100
  params:
  - name: a
    low: 0.1
    high: 1.0
    easy: low
    sets: goal
    doc: required gripper closure on the bottom handle (fraction, 1 = real grasp)
  - name: r
    low: 0.03
    high: 1.0
    easy: low
    sets: init
    doc: maximum start distance of the gripper from the bottom handle (m)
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
- name: pull_bottom_drawer_open
  text: Pull the bottom drawer open so that wooden_cabinet_1_bottom_region is open.
  goal: (Open wooden_cabinet_1_bottom_region ?f)
  init: []
  start: previous
  horizon: 200
  params:
  - name: f
    low: 0.1
    high: 1.0
    easy: low
    sets: goal
    doc: fraction of the way from closed to LIBERO's open threshold the bottom drawer must reach (fraction)
  ladder:
  - f: 0.1
  - f: 0.2
  - f: 0.35
  - f: 0.5
  - f: 0.65
  - f: 0.8
  - f: 1.0
