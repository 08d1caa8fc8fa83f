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
    low: 0.01
    high: 0.3
    easy: high
    sets: goal
    doc: how close the gripper must get to the stove knob (m)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: how far from the stove knob the gripper may start (m)
  ladder:
  - d: 0.2
    r: 0.25
  - d: 0.15
    r: 0.3
  - d: 0.1
    r: 0.4
  - d: 0.07
    r: 0.55
  - d: 0.04
    r: 0.75
  - d: 0.02
    r: 1.0
- name: turn_on_stove
  text: Turn the knob of flat_stove_1 so that flat_stove_1 is turned on.
  goal: (TurnOn flat_stove_1 ?f)
  init:
  - (Reach robot0_gripper flat_stove_1_knob_region ?r)
  start: previous
  horizon: 120
  params:
  - name: f
    low: 0.1
    high: 1.0
    easy: low
    sets: goal
    doc: how far the stove knob must turn toward LIBERO's turn-on threshold (fraction)
  - name: r
    low: 0.02
    high: 0.05
    easy: low
    sets: init
    doc: how far from the stove knob the gripper may start (m)
  ladder:
  - f: 0.1
    r: 0.02
  - f: 0.25
    r: 0.025
  - f: 0.4
    r: 0.03
  - f: 0.6
    r: 0.035
  - f: 0.8
    r: 0.04
  - f: 1.0
    r: 0.05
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
    low: 0.01
    high: 0.3
    easy: high
    sets: goal
    doc: how close the gripper must get to the moka pot's handle (m)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: how far from the moka pot's handle the gripper may start (m)
  ladder:
  - d: 0.2
    r: 0.25
  - d: 0.15
    r: 0.3
  - d: 0.1
    r: 0.4
  - d: 0.07
    r: 0.55
  - d: 0.04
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
    doc: required gripper closure on the moka pot's handle (fraction, 1 = real grasp)
  - name: r
    low: 0.02
    high: 0.05
    easy: low
    sets: init
    doc: how far from the moka pot's handle the gripper may start (m)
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
- name: lift_moka_pot
  text: Lift moka_pot_1 off kitchen_table.
  goal: (Lift moka_pot_1 kitchen_table ?h)
  init:
  - (TurnOn flat_stove_1)
  - (Grasp moka_pot_1_handle_region)
  start: previous
  horizon: 80
  hold: 10
  params:
  - name: h
    low: 0.0
    high: 0.15
    easy: low
    sets: goal
    doc: height of the moka pot's bottom above the table top (m)
  ladder:
  - h: 0.0
  - h: 0.02
  - h: 0.04
  - h: 0.06
  - h: 0.08
  - h: 0.1
- name: carry_moka_over_stove
  text: Carry moka_pot_1 until it is held above flat_stove_1_cook_region.
  goal: "(And\n  (Align moka_pot_1 flat_stove_1_cook_region ?d)\n  (Proximity moka_pot_1 flat_stove_1_cook_region\
    \ ?z))"
  init:
  - (TurnOn flat_stove_1)
  - (Proximity moka_pot_1 flat_stove_1_cook_region ?r)
  start: previous
  horizon: 160
  params:
  - name: d
    low: 0.01
    high: 0.3
    easy: high
    sets: goal
    doc: xy tolerance of the held moka pot from the stove's cook region (m)
  - name: z
    low: 0.1
    high: 0.5
    easy: high
    sets: goal
    doc: 3-D tolerance of the held moka pot from the stove's cook region (m)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: how far from the stove's cook region the held moka pot may start (m)
  ladder:
  - d: 0.2
    r: 0.2
    z: 0.35
  - d: 0.15
    r: 0.3
    z: 0.3
  - d: 0.1
    r: 0.4
    z: 0.25
  - d: 0.07
    r: 0.55
    z: 0.2
  - d: 0.04
    r: 0.75
    z: 0.17
  - d: 0.02
    r: 1.0
    z: 0.15
- name: lower_moka_to_stove
  text: Lower moka_pot_1 until it is just above flat_stove_1_cook_region.
  goal: "(And\n  (Align moka_pot_1 flat_stove_1_cook_region ?d)\n  (Proximity moka_pot_1 flat_stove_1_cook_region\
    \ ?z))"
  init:
  - (TurnOn flat_stove_1)
  - (Proximity moka_pot_1 flat_stove_1_cook_region ?r)
  start: previous
  horizon: 100
  params:
  - name: d
    low: 0.01
    high: 0.15
    easy: high
    sets: goal
    doc: xy tolerance of the held moka pot from the stove's cook region (m)
  - name: z
    low: 0.02
    high: 0.2
    easy: high
    sets: goal
    doc: 3-D tolerance of the held moka pot from the stove's cook region (m)
  - name: r
    low: 0.06
    high: 0.2
    easy: low
    sets: init
    doc: how far from the stove's cook region the held moka pot may start (m)
  ladder:
  - d: 0.1
    r: 0.08
    z: 0.12
  - d: 0.08
    r: 0.1
    z: 0.1
  - d: 0.06
    r: 0.11
    z: 0.08
  - d: 0.04
    r: 0.13
    z: 0.06
  - d: 0.02
    r: 0.15
    z: 0.04
- name: release_moka_on_stove
  text: Open the gripper so that moka_pot_1 rests on flat_stove_1_cook_region.
  goal: "(And\n  (TurnOn flat_stove_1)\n  (On moka_pot_1 flat_stove_1_cook_region)\n  (Not (Contact moka_pot_1)))"
  init:
  - (TurnOn flat_stove_1)
  start: previous
  horizon: 60
  params: []
  ladder: []
