version: 1
author: llm
target:
  bddl: libero_10/KITCHEN_SCENE3_turn_on_the_stove_and_put_the_moka_pot_on_it.bddl
  language: turn on the stove and put the moka pot on it
  goal: null
grasp: pinch
control: top-down
subtasks:
- name: reach_stove_knob
  text: Move the gripper close to flat_stove_1_knob_region.
  goal: (Reach robot0_gripper flat_stove_1_knob_region ?d)
  init:
  - (Reach robot0_gripper flat_stove_1_knob_region ?r)
  start: reset
  horizon: 100
  params:
  - name: d
    low: 0.02
    high: 0.3
    easy: high
    sets: goal
    doc: goal distance tolerance between gripper and stove knob region (m)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: start distance bound of the gripper from the stove knob region (m)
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
- name: turn_on_stove
  text: Turn on flat_stove_1 by turning its knob.
  goal: (TurnOn flat_stove_1 ?f)
  init:
  - (Reach robot0_gripper flat_stove_1_knob_region ?r)
  start: previous
  horizon: 150
  params:
  - name: f
    low: 0.1
    high: 1.0
    easy: low
    sets: goal
    doc: fraction of the way from off to LIBERO's turn-on threshold for the stove knob
  - name: r
    low: 0.03
    high: 1.0
    easy: low
    sets: init
    doc: start distance bound of the gripper from the stove knob region (m)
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
- name: reach_moka_handle
  text: Move the gripper close to moka_pot_1_handle_region.
  goal: (Reach robot0_gripper moka_pot_1_handle_region ?d)
  init:
  - (TurnOn flat_stove_1)
  - (Reach robot0_gripper moka_pot_1_handle_region ?r)
  start: previous
  horizon: 100
  params:
  - name: d
    low: 0.02
    high: 0.3
    easy: high
    sets: goal
    doc: goal distance tolerance between gripper and moka pot handle region (m)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: start distance bound of the gripper from the moka pot handle region (m)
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
- name: grasp_moka_handle
  text: Grasp moka_pot_1 at moka_pot_1_handle_region.
  goal: (Grasp moka_pot_1_handle_region ?a)
  init:
  - (TurnOn flat_stove_1)
  - (Reach robot0_gripper moka_pot_1_handle_region ?r)
  start: previous
  horizon: 80
  params:
  - name: a
    low: 0.1
    high: 1.0
    easy: low
    sets: goal
    doc: required gripper closure on the moka pot handle (fraction, 1 = real grasp)
  - name: r
    low: 0.03
    high: 1.0
    easy: low
    sets: init
    doc: start distance bound of the gripper from the moka pot handle region (m)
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
- name: lift_moka_pot
  text: Lift moka_pot_1 off the kitchen_table.
  goal: (Lift moka_pot_1 kitchen_table ?h)
  init:
  - (TurnOn flat_stove_1)
  - (Grasp moka_pot_1_handle_region)
  start: previous
  horizon: 80
  hold: 10
  params:
  - name: h
    low: -0.01
    high: 0.08
    easy: low
    sets: goal
    doc: height of the moka pot bottom above the table top (m)
  ladder:
  - h: 0.0
  - h: 0.01
  - h: 0.02
  - h: 0.035
  - h: 0.05
  - h: 0.065
  - h: 0.08
- name: carry_moka_over_stove
  text: Carry moka_pot_1 until it is held above flat_stove_1_cook_region.
  goal: "(And\n  (Align moka_pot_1 flat_stove_1_cook_region ?d)\n  (Proximity moka_pot_1 flat_stove_1_cook_region\
    \ ?z))"
  init:
  - (TurnOn flat_stove_1)
  - (Proximity moka_pot_1 flat_stove_1_cook_region ?r)
  start: previous
  horizon: 150
  params:
  - name: d
    low: 0.02
    high: 0.3
    easy: high
    sets: goal
    doc: xy tolerance of the held moka pot from the stove cook region (m)
  - name: z
    low: 0.15
    high: 0.5
    easy: high
    sets: goal
    doc: 3-D tolerance of the held moka pot from the stove cook region (m)
  - name: r
    low: 0.08
    high: 1.0
    easy: low
    sets: init
    doc: start distance bound of the held moka pot from the stove cook region (m)
  ladder:
  - d: 0.3
    r: 0.08
    z: 0.5
  - d: 0.2
    r: 0.15
    z: 0.4
  - d: 0.12
    r: 0.25
    z: 0.3
  - d: 0.08
    r: 0.4
    z: 0.25
  - d: 0.05
    r: 0.6
    z: 0.2
  - d: 0.03
    r: 0.8
    z: 0.17
  - d: 0.02
    r: 1.0
    z: 0.15
- name: lower_moka_to_stove
  text: Lower the held moka_pot_1 down close to flat_stove_1_cook_region.
  goal: "(And\n  (Align moka_pot_1 flat_stove_1_cook_region ?d)\n  (Proximity moka_pot_1 flat_stove_1_cook_region\
    \ ?z))"
  init:
  - (TurnOn flat_stove_1)
  - (Proximity moka_pot_1 flat_stove_1_cook_region ?r)
  start: previous
  horizon: 100
  params:
  - name: d
    low: 0.02
    high: 0.15
    easy: high
    sets: goal
    doc: xy tolerance of the held moka pot from the stove cook region (m)
  - name: z
    low: 0.03
    high: 0.2
    easy: high
    sets: goal
    doc: 3-D tolerance of the held moka pot from the stove cook region (m)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: start distance bound of the held moka pot from the stove cook region (m)
  ladder:
  - d: 0.12
    r: 0.05
    z: 0.18
  - d: 0.09
    r: 0.1
    z: 0.14
  - d: 0.07
    r: 0.15
    z: 0.11
  - d: 0.05
    r: 0.25
    z: 0.08
  - d: 0.04
    r: 0.4
    z: 0.06
  - d: 0.03
    r: 0.7
    z: 0.045
  - d: 0.02
    r: 1.0
    z: 0.03
- name: release_moka_on_stove
  text: Release moka_pot_1 so that it rests on flat_stove_1_cook_region.
  goal: "(And\n  (TurnOn flat_stove_1)\n  (On moka_pot_1 flat_stove_1_cook_region)\n  (Not (Contact moka_pot_1)))"
  init:
  - (TurnOn flat_stove_1)
  - (Proximity moka_pot_1 flat_stove_1_cook_region ?r)
  start: previous
  horizon: 60
  params:
  - name: r
    low: 0.03
    high: 1.0
    easy: low
    sets: init
    doc: start distance bound of the held moka pot from the stove cook region (m)
  ladder:
  - r: 0.03
  - r: 0.05
  - r: 0.1
  - r: 0.2
  - r: 0.4
  - r: 0.7
  - r: 1.0
