# Task 2 team plan at 1c375ae, lift and carry only: the lift starts from a sampler-built grasp
# (start: reset). For benchmarks/results/log_std_init.md.
version: 1
author: team
grasp: pinch
control: top-down
target:
  bddl: libero_90/KITCHEN_SCENE7_put_the_white_bowl_on_the_plate.bddl
  language: lift the white bowl and carry it over the plate
subtasks:
- name: lift_bowl
  text: lift the bowl off the microwave
  goal: (Lift white_bowl_1 microwave_1 ?h)
  init:
  - (Grasp white_bowl_1)
  start: reset
  horizon: 50
  hold: 10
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
  text: carry the bowl low over the plate
  goal: (And (Align white_bowl_1 plate_1 ?d) (Proximity white_bowl_1 plate_1 ?z))
  init:
  - (Align white_bowl_1 plate_1 ?r)
  start: previous
  horizon: 100
  params:
  - name: d
    low: 0.02
    high: 0.2
    easy: high
    sets: goal
    doc: xy tolerance around the plate (m; over the plate always counts)
  - name: z
    low: 0.1
    high: 0.3
    easy: high
    sets: goal
    doc: the bowl ends within this distance of the plate (m), so it is carried low,
      not lifted out of the arm's comfortable reach
  - name: r
    low: 0.3
    high: 1.0
    easy: low
    sets: init
    doc: start with the bowl in hand within this xy distance of the plate (m)
  ladder:
  - d: 0.1
    z: 0.3
    r: 0.3
  - d: 0.05
    z: 0.2
    r: 0.35
  - d: 0.03
    z: 0.15
    r: 0.45
  - d: 0.03
    z: 0.15
    r: 1.0
