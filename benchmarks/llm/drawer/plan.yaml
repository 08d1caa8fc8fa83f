version: 1
author: llm
target:
  bddl: libero_90/KITCHEN_SCENE1_open_the_bottom_drawer_of_the_cabinet.bddl
  language: open the bottom drawer of the cabinet
  goal: null
subtasks:
- name: reach_bottom_handle
  text: Move the gripper close to wooden_cabinet_1_bottom_handle, the handle of the bottom drawer of wooden_cabinet_1.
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
    doc: goal distance tolerance between gripper and bottom handle (m)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: max start distance of the gripper from the bottom handle (m)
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
    doc: max start distance of the gripper from the bottom handle (m)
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
- name: pull_bottom_drawer_partly
  text: Pull wooden_cabinet_1_bottom_handle to open the bottom drawer (wooden_cabinet_1_bottom_region)
    about halfway.
  goal: (Open wooden_cabinet_1_bottom_region ?f)
  init:
  - (Reach robot0_gripper wooden_cabinet_1_bottom_handle ?r)
  start: previous
  horizon: 100
  params:
  - name: f
    low: 0.05
    high: 0.5
    easy: low
    sets: goal
    doc: required opening of the bottom drawer (fraction of LIBERO's open threshold)
  - name: r
    low: 0.02
    high: 0.05
    easy: low
    sets: init
    doc: max start distance of the gripper from the bottom handle (m)
  ladder:
  - f: 0.1
    r: 0.02
  - f: 0.15
    r: 0.025
  - f: 0.2
    r: 0.03
  - f: 0.28
    r: 0.035
  - f: 0.35
    r: 0.04
  - f: 0.42
    r: 0.045
  - f: 0.5
    r: 0.05
- name: open_bottom_drawer
  text: Pull the bottom drawer further until wooden_cabinet_1_bottom_region is fully open.
  goal: (Open wooden_cabinet_1_bottom_region ?f)
  init:
  - (Open wooden_cabinet_1_bottom_region 0.5)
  - (Reach robot0_gripper wooden_cabinet_1_bottom_handle ?r)
  start: previous
  horizon: 120
  params:
  - name: f
    low: 0.5
    high: 1.0
    easy: low
    sets: goal
    doc: required opening of the bottom drawer (fraction of LIBERO's open threshold)
  - name: r
    low: 0.02
    high: 0.05
    easy: low
    sets: init
    doc: max start distance of the gripper from the bottom handle (m)
  ladder:
  - f: 0.58
    r: 0.02
  - f: 0.65
    r: 0.025
  - f: 0.72
    r: 0.03
  - f: 0.8
    r: 0.035
  - f: 0.87
    r: 0.04
  - f: 0.94
    r: 0.045
  - f: 1.0
    r: 0.05
