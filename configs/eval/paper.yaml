# The paper's experiments (Steinkamp et al., III) on the simulator with the
# CamBoard Nano's noise. `graspflow eval --suite configs/eval/paper.yaml
# --report docs/results` records every sequence (deterministic: seed) into
# out/eval/ and evaluates graphs/paper.yaml on it; `--check` fails when an
# `expect` figure is not reached. The paper's figure for each experiment is
# shown beside ours.
name: paper
graph: ../../graphs/paper.yaml
seed: 2
sequences:
  # Mode accuracy (III.A): kitchen and desk tables, doors, a pot.
  - {name: crowded kitchen table (80 % hidden), scene: ../scenes/crowded_table.yaml,
     expect: {accuracy: 0.99}, paper: "tabletop 100 %, plane found at 80 % occlusion"}
  - {name: desk with box mug ball, scene: ../scenes/table_objects.yaml, expect: {accuracy: 0.99},
     paper: "tabletop 100 %"}
  - {name: book on a table (2.5 cm), scene: ../scenes/book_on_table.yaml, expect: {accuracy: 0.99},
     paper: "separate plane from 1.9 cm"}
  - {name: door knob, scene: ../scenes/door_knob.yaml, expect: {accuracy: 0.99}, paper: "doorknob 100 %"}
  - {name: door lever, scene: ../scenes/door_lever.yaml, expect: {accuracy: 0.99}, paper: "doorknob 100 %"}
  - {name: keypad, scene: ../scenes/keypad.yaml, paper: "doorknob mode (keypads, II.C)"}
  - {name: pot handle, scene: ../scenes/pot_handle.yaml, expect: {accuracy: 0.75}, paper: "pot handle 85 %"}
  - {name: shelf, scene: ../scenes/shelf.yaml, paper: "–"}
  # Grasp accuracy against distance (III.B, Fig. 7): an eraser from above, 80 to 20 cm.
  - {name: eraser from above, scene: ../scenes/eraser_topdown.yaml,
     expect: {accuracy: 0.99, grasp_median_mm: 6.0}, paper: "grasp points within 5-6 mm"}
