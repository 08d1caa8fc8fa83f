version: 1
author: team
target:
  bddl: libero_10/KITCHEN_SCENE3_turn_on_the_stove_and_put_the_moka_pot_on_it.bddl
  language: turn on the stove and put the moka pot on it
  goal: null
grasp: pinch
control: top-down
subtasks:
- name: turn_on_stove
  text: turn the stove's knob on
  goal: (TurnOn flat_stove_1 ?f)
  init:
  - (Reach robot0_gripper flat_stove_1_knob_region ?r)
  start: reset
  horizon: 100
  params:
  - name: f
    low: 0.2
    high: 1.0
    easy: low
    sets: goal
    doc: fraction of LIBERO's turn-on threshold
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: start distance from the knob (m)
  ladder:
  - f: 0.2
    r: 0.1
  - f: 0.4
    r: 0.2
  - f: 0.7
    r: 0.4
  - f: 1.0
    r: 0.7
  - f: 1.0
    r: 1.0
- name: reach_pot
  text: move the gripper to the moka pot's handle
  goal: (Reach robot0_gripper moka_pot_1_handle_region ?d)
  init:
  - (TurnOn flat_stove_1)
  - (Reach robot0_gripper moka_pot_1_handle_region ?r)
  start: previous
  horizon: 80
  budget: 2.0
  params:
  - name: d
    low: 0.0
    high: 0.1
    easy: high
    sets: goal
    doc: reach tolerance around the handle (m; 0 = inside its box)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: start distance from the handle (m)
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
- name: grasp_pot
  text: close the fingers on the moka pot's handle
  goal: (Grasp moka_pot_1_handle_region ?a)
  init:
  - (TurnOn flat_stove_1)
  - (Reach robot0_gripper moka_pot_1_handle_region 0.05)
  start: previous
  horizon: 60
  hold: 10
  budget: 2.0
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
- name: carry_pot
  text: carry the pot low over the stove's cooking region
  goal: (And (Align moka_pot_1 flat_stove_1_cook_region ?d) (Proximity moka_pot_1 flat_stove_1_cook_region
    ?z))
  init:
  - (TurnOn flat_stove_1)
  - (Align moka_pot_1 flat_stove_1_cook_region ?r)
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
    low: 0.15
    high: 0.4
    easy: high
    sets: goal
    doc: the pot ends within this distance of the cooking region (m) so it is carried low
  - name: r
    low: 0.1
    high: 1.0
    easy: low
    sets: init
    doc: start within this xy distance (m); the grasped pot is 0.2-0.25 m from the region, so tighter
      rungs build their starts
  ladder:
  - d: 0.05
    z: 0.4
    r: 0.1
  - d: 0.03
    z: 0.3
    r: 0.15
  - d: 0.02
    z: 0.25
    r: 0.2
  - d: 0.02
    z: 0.25
    r: 1.0
- name: place_pot
  text: set the pot down on the cooking region
  goal: (And (TurnOn flat_stove_1) (On moka_pot_1 flat_stove_1_cook_region))
  init:
  - (TurnOn flat_stove_1)
  - (Proximity moka_pot_1 flat_stove_1_cook_region ?r)
  start: previous
  horizon: 80
  params:
  - name: r
    low: 0.15
    high: 1.0
    easy: low
    sets: init
    doc: start within this distance (m; the pot's origin is 7 cm above its base)
  ladder:
  - r: 0.15
  - r: 0.2
  - r: 0.3
  - r: 0.5
  - r: 1.0
