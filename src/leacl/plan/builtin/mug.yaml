# Team-written plan for LEACL benchmark task 5: "put the yellow and white mug in the microwave
# and close it" (the microwave starts open). Seven subtasks (the paper's human experts used
# five): reach the mug's handle, grasp it, lift the mug, carry it to the microwave's opening,
# put it in, let go and take the hand out, close the door. The mug is held by its handle: under
# `control: top-down` a hand over the mug cannot follow it under the microwave's roof, a hand
# holding the handle stays in front of the roof while the mug goes in (docs/plans.md, "Task 5").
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
  text: move the gripper to the mug's handle
  goal: (Reach robot0_gripper white_yellow_mug_1_handle_region ?d)
  init:
  - (Reach robot0_gripper white_yellow_mug_1_handle_region ?r)
  start: reset
  horizon: 80
  budget: 2  # run 1: the reach into the handle's 2 cm box was cut by an equal share (286k of 2M)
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
  text: close the fingers on the mug's handle
  goal: (Grasp white_yellow_mug_1_handle_region ?a)
  init:
  - (Reach robot0_gripper white_yellow_mug_1_handle_region 0.05)
  start: previous
  horizon: 60
  hold: 5  # longer than a pinch's first-step flicker, shorter than pressing against a stop (docs/plans.md, "Lasting success")
  budget: 2  # run 1: cut by an equal share at 20% training success
  params:
  - {name: a, low: 0.5, high: 1.0, easy: low, sets: goal, doc: gripper closure (1 = both pads touch)}
  ladder:
  - {a: 0.6}
  - {a: 0.8}
  - {a: 0.95}
  - {a: 1.0}
- name: lift_mug
  text: lift the mug off the table
  goal: (Lift white_yellow_mug_1 ?h)
  init:
  - (Grasp white_yellow_mug_1_handle_region)
  start: previous
  horizon: 50
  hold: 10  # the mug must stay up 0.5 s: a pinch that slips does not count
  params:
  - {name: h, low: 0.0, high: 0.08, easy: low, sets: goal, doc: "height of the mug's bottom above the table (m); the microwave's floor is 4.4 cm above it"}
  ladder:
  - {h: 0.0}
  - {h: 0.02}
  - {h: 0.05}
- name: carry_mug
  text: carry the mug to the microwave's opening
  goal: (Proximity white_yellow_mug_1 microwave_1_heating_region ?z)
  init:
  - (Grasp white_yellow_mug_1_handle_region)
  start: previous
  horizon: 100
  params:
  - {name: z, low: 0.1, high: 0.5, easy: high, sets: goal, doc: "the mug's origin (its base) ends within this distance of the heating region's centre (m); the lifted mug starts 0.3-0.4 m from it, and held in front of the roof at the floor's height it is 0.12 m away"}
  ladder:
  - {z: 0.35}
  - {z: 0.3}
  - {z: 0.25}
  - {z: 0.2}
  - {z: 0.15}
  - {z: 0.13}
- name: insert_mug
  text: put the mug into the microwave
  goal: (In white_yellow_mug_1 microwave_1_heating_region)
  init:
  - (Proximity white_yellow_mug_1 microwave_1_heating_region 0.13)
  start: previous
  horizon: 80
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
