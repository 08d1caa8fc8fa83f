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
    low: 0.03
    high: 1.0
    easy: low
    sets: init
    doc: start distance bound of the gripper from the bottom handle (m)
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
- name: pull_bottom_drawer_open
  text: Pull the bottom drawer open so that wooden_cabinet_1_bottom_region is open.
  goal: (Open wooden_cabinet_1_bottom_region ?f)
  init:
  - (Reach robot0_gripper wooden_cabinet_1_bottom_handle ?r)
  start: previous
  horizon: 200
  params:
  - name: f
    low: 0.1
    high: 1.0
    easy: low
    sets: goal
    doc: fraction of the way from closed to LIBERO's open threshold for the bottom drawer
  - name: r
    low: 0.03
    high: 1.0
    easy: low
    sets: init
    doc: start distance bound of the gripper from the bottom handle (m)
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
