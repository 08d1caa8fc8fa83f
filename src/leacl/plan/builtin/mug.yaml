# Team-written plan for LEACL benchmark task 5: "put the yellow and white mug in the microwave
# and close it" (the microwave starts open). Five subtasks, as the paper's human experts used:
# reach the mug, grasp it, carry it into the microwave, let go of it, close the door.
# Later subtasks start where the previous one succeeded, with held-object starts near the goal
# at the easy end of their ladders (docs/plans.md, "Held-object starts"); the last one starts
# with the mug already inside; its ladder asks for the door closed further and further.
version: 1
author: team
grasp: pinch  # a grasp presses the object between the pads, not only touches it (docs/task-language.md, "Grasped")
control: top-down  # position, yaw and gripper; the gripper stays pointing down, so a held object cannot be tipped by the wrist (docs/simulator.md, "Control modes")
target:
  bddl: libero_10/KITCHEN_SCENE6_put_the_yellow_and_white_mug_in_the_microwave_and_close_it.bddl
  language: put the yellow and white mug in the microwave and close it
subtasks:
- name: reach_mug
  text: move the gripper to the yellow and white mug
  goal: (Reach robot0_gripper white_yellow_mug_1 ?d)
  init:
  - (Reach robot0_gripper white_yellow_mug_1 ?r)
  start: reset
  horizon: 80
  params:
  - {name: d, low: 0.0, high: 0.1, easy: high, sets: goal, doc: reach tolerance (m)}
  - {name: r, low: 0.05, high: 1.0, easy: low, sets: init, doc: start distance (m)}
  ladder:
  - {d: 0.1, r: 0.2}
  - {d: 0.05, r: 0.3}
  - {d: 0.02, r: 0.5}
  - {d: 0.0, r: 0.7}
  - {d: 0.0, r: 1.0}
- name: grasp_mug
  text: close the fingers on the mug
  goal: (Grasp white_yellow_mug_1 ?a)
  init:
  - (Reach robot0_gripper white_yellow_mug_1 0.12)
  start: previous
  horizon: 60
  hold: 10  # the pinch must last 0.5 s: one that flickers true while the fingers close does not count
  params:
  - {name: a, low: 0.5, high: 1.0, easy: low, sets: goal, doc: gripper closure (1 = both pads touch)}
  ladder:
  - {a: 0.6}
  - {a: 0.8}
  - {a: 0.95}
  - {a: 1.0}
- name: carry_mug
  text: carry the mug into the microwave
  goal: (In white_yellow_mug_1 microwave_1_heating_region)
  init:
  - (Proximity white_yellow_mug_1 microwave_1_heating_region ?r)
  start: previous
  horizon: 120
  params:
  - {name: r, low: 0.35, high: 1.0, easy: low, sets: init, doc: "start with the mug in hand within this distance (m); the grasped mug is 0.3-0.4 m from the region, and closer starts would often put the hand under the microwave's roof"}
  ladder:
  - {r: 0.35}
  - {r: 1.0}
- name: release_mug
  text: let go of the mug and take the hand out of the heating region
  goal: (And (PlaceIn white_yellow_mug_1 microwave_1_heating_region) (GripperOut microwave_1_heating_region))
  init:
  - (In white_yellow_mug_1 microwave_1_heating_region)
  start: previous
  horizon: 60
- name: close_microwave
  text: close the microwave door
  goal: (And (In white_yellow_mug_1 microwave_1_heating_region) (Close microwave_1 ?f))
  init:
  - (In white_yellow_mug_1 microwave_1_heating_region)
  start: previous
  horizon: 120
  params:
  - {name: f, low: 0.1, high: 1.0, easy: low, sets: goal, doc: how far from open back to closed}
  ladder:
  - {f: 0.1}
  - {f: 0.3}
  - {f: 0.6}
  - {f: 1.0}
