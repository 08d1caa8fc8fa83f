version: 1
author: team
target:
  bddl: libero_90/KITCHEN_SCENE7_put_the_white_bowl_on_the_plate.bddl
  language: put the white bowl on the plate
  goal: null
grasp: pinch
control: top-down
subtasks:
- name: reach_bowl
  text: move the gripper to the white bowl
  goal: (Reach robot0_gripper white_bowl_1 ?d)
  init:
  - (Reach robot0_gripper white_bowl_1 ?r)
  start: reset
  horizon: 80
  params:
  - name: d
    low: 0.0
    high: 0.3
    easy: high
    sets: goal
    doc: reach tolerance around the bowl (m; 0 = inside its box)
  - name: r
    low: 0.05
    high: 1.0
    easy: low
    sets: init
    doc: start distance from the bowl (m)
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
- name: grasp_bowl
  text: close the fingers across the middle of the bowl
  goal: (Grasp white_bowl_1_center_region ?a)
  init:
  - (Reach robot0_gripper white_bowl_1 0.05)
  start: previous
  horizon: 60
  params:
  - name: a
    low: 0.5
    high: 1.0
    easy: low
    sets: goal
    doc: gripper closure required with the hand over the bowl's middle (1 = both pads touch the bowl)
  ladder:
  - a: 0.6
  - a: 0.8
  - a: 0.95
  - a: 1.0
- name: lift_bowl
  text: lift the bowl off the microwave
  goal: (Lift white_bowl_1 microwave_1 ?h)
  init:
  - (Grasp white_bowl_1)
  start: previous
  horizon: 50
  hold: 10
  gripper: closed
  params:
  - name: h
    low: 0.0
    high: 0.05
    easy: low
    sets: goal
    doc: height of the bowl's bottom above the microwave's top (m)
  ladder:
  - h: 0.0
  - h: 0.01
  - h: 0.02
- name: carry_bowl
  text: carry the bowl over the plate
  goal: (And (Align white_bowl_1 plate_1_center_region ?d) (Proximity white_bowl_1 plate_1 ?z))
  init:
  - (Grasp white_bowl_1)
  start: previous
  horizon: 100
  gripper: closed
  params:
  - name: d
    low: 0.02
    high: 0.25
    easy: high
    sets: goal
    doc: xy tolerance around the plate's middle (m; over its middle 3 x 3 cm always counts); the lifted
      bowl starts 0.2-0.35 m from it
  - name: z
    low: 0.1
    high: 0.5
    easy: high
    sets: goal
    doc: the bowl ends within this distance of the plate (m), so it is not raised out of the arm's comfortable
      reach; the descent is the place's
  ladder:
  - d: 0.2
    z: 0.5
  - d: 0.12
    z: 0.45
  - d: 0.06
    z: 0.4
  - d: 0.04
    z: 0.4
- name: lower_bowl
  text: lower the bowl onto the middle of the plate
  goal: (Proximity white_bowl_1 plate_1_center_region ?z)
  init:
  - (Lift white_bowl_1 plate_1 0.15)
  start: previous
  horizon: 60
  gripper: closed
  params:
  - name: z
    low: 0.03
    high: 0.35
    easy: high
    sets: goal
    doc: the bowl's origin (its base) ends within this distance of the plate's middle (m; the site's centre
      is 1 cm above the plate's origin); carry_bowl ends about 0.3 m above it, and at 0.05 the bowl hangs
      just above the plate's middle, where letting go puts it on the plate (On wants its centre within
      3 cm of the plate's)
  ladder:
  - z: 0.3
  - z: 0.2
  - z: 0.15
  - z: 0.1
  - z: 0.07
  - z: 0.05
- name: place_bowl
  text: put the bowl down on the plate
  goal: (On white_bowl_1 plate_1)
  init:
  - (Proximity white_bowl_1 plate_1_center_region ?r)
  start: previous
  horizon: 50
  params:
  - name: r
    low: 0.02
    high: 0.1
    easy: low
    sets: init
    doc: start with the bowl in hand within this distance of the plate's middle (m; lower_bowl ends within
      0.05)
  ladder:
  - r: 0.03
  - r: 0.04
  - r: 0.05
