# The paper's experiments (Steinkamp et al., III) on the simulator with the
# CamBoard Nano's noise. `graspflow eval --suite configs/eval/paper.yaml
# --report docs/results` records every sequence (deterministic: seed) into
# a temporary folder (or --work DIR) and evaluates graphs/paper.yaml on it; `--check` fails when an
# `expect` figure is not reached. The paper's figure for each experiment is
# shown beside ours. `bash scripts/results.sh` turns it into docs/results.md.
name: paper
graph: ../../graphs/paper.yaml
seed: 2
sequences:
  # Mode accuracy (III.A): kitchen and desk tables, doors, a pot.
  - {name: crowded kitchen table, scene: ../scenes/crowded_table.yaml,
     expect: {accuracy: 0.99, recall: 0.9}, paper: "tabletop 100 %"}
  - {name: desk with box mug ball, scene: ../scenes/table_objects.yaml, expect: {accuracy: 0.99},
     paper: "tabletop 100 %"}
  - {name: book on a table (2.5 cm), scene: ../scenes/book_on_table.yaml, expect: {accuracy: 0.99},
     paper: "separate plane from 1.9 cm"}
  - {name: door knob, scene: ../scenes/door_knob.yaml, expect: {accuracy: 0.99}, paper: "doorknob 100 %"}
  - {name: door lever, scene: ../scenes/door_lever.yaml, expect: {accuracy: 0.99}, paper: "doorknob 100 %"}
  - {name: keypad, scene: ../scenes/keypad.yaml, paper: "doorknob mode (keypads, II.C)"}
  # Beyond the paper (its future work): the hand passes one object and takes
  # another, the camera looking between them; `target` should be the taken one
  # on the last 30 cm (intent).
  - {name: pass and take, scene: ../scenes/pass_and_take.yaml, expect: {accuracy: 0.99, intent: 0.95}}
  # ... and heads for one object, then veers to the other (a bending path).
  - {name: veer and take, scene: ../scenes/veer_and_take.yaml, expect: {accuracy: 0.99, intent: 0.95}}
  - {name: pot handle, scene: ../scenes/pot_handle.yaml, expect: {accuracy: 0.9}, paper: "pot handle 85 %"}
  # Beyond the paper: the counter in view is the prominent plane, and the hand
  # goes for the handle (the gate's `policy: confidence`).
  - {name: pot on a counter, scene: ../scenes/pot_on_counter.yaml, expect: {accuracy: 0.65},
     paper: "– (tabletop by the paper's rule)"}
  # A shelf at eye level: the back wall is the prominent plane, the board the
  # jar and can stand on is seen edge-on (the tabletop rule's support from bases).
  - {name: shelf, scene: ../scenes/shelf.yaml, expect: {accuracy: 0.99, recall: 0.95}, paper: "–"}
  # Grasp accuracy against distance (III.B, Fig. 7): an eraser from above, 80 to 20 cm.
  - {name: eraser from above, scene: ../scenes/eraser_topdown.yaml,
     expect: {accuracy: 0.99, grasp_median_mm: 5.0}, paper: "grasp points within 5-6 mm"}
  # Mode changes (decision delay): desk, door lever, pot, eraser, 60 frames each, one
  # sequence; the hand jumps between scenes, orientation included (harder than a
  # real reach: the gravity low-pass filter lags behind the jump).
  - {name: mode changes desk-lever-pot-eraser, scene: ../scenes/table_objects.yaml, frames: 60,
     then: [../scenes/door_lever.yaml, ../scenes/pot_handle.yaml, ../scenes/eraser_topdown.yaml]}
  # Occlusion sweep (III.A: planes found with 80 % of the table hidden).
  - {name: occlusion 0 %, scene: ../scenes/sweeps/occlusion_0.yaml, expect: {accuracy: 0.99}}
  - {name: occlusion 20 %, scene: ../scenes/sweeps/occlusion_20.yaml, expect: {accuracy: 0.99}}
  - {name: occlusion 40 %, scene: ../scenes/sweeps/occlusion_40.yaml, expect: {accuracy: 0.99}}
  - {name: occlusion 60 %, scene: ../scenes/sweeps/occlusion_60.yaml, expect: {accuracy: 0.99}}
  - {name: occlusion 80 %, scene: ../scenes/sweeps/occlusion_80.yaml, expect: {accuracy: 0.99},
     paper: "tabletop at 80 % hidden"}
  # Stacked planes: the eraser on a book 10-35 mm thick (found on its own from 1.9 cm).
  - {name: book 10 mm, scene: ../scenes/sweeps/book_10mm.yaml}
  - {name: book 15 mm, scene: ../scenes/sweeps/book_15mm.yaml}
  - {name: book 19 mm, scene: ../scenes/sweeps/book_19mm.yaml, paper: "separate from 19 mm"}
  - {name: book 25 mm, scene: ../scenes/sweeps/book_25mm.yaml}
  - {name: book 35 mm, scene: ../scenes/sweeps/book_35mm.yaml}
# Planar noise of the camera model (Figs. 8, 9): a wall at each distance.
noise: {camera: ../cameras/camboard_nano.yaml, distances: [0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0],
        frames: 3}
plots:
  - {name: fig7_eraser_error_by_distance, kind: distance, sequence: eraser from above,
     title: "Eraser from above: grasp point error against distance (paper Fig. 7)"}
  - {name: occlusion_sweep, kind: sweep, x: support_hidden, y: [accuracy, recall],
     sequences: [occlusion 0 %, occlusion 20 %, occlusion 40 %, occlusion 60 %, occlusion 80 %],
     title: "Tabletop mode and eraser recall against the share of the table hidden",
     x_label: "table hidden in view (%, measured)", y_label: "%"}
  - {name: stacked_plane_sweep, kind: sweep, x: [10, 15, 19, 25, 35], y: [grasp_median_mm, width_median_mm],
     sequences: [book 10 mm, book 15 mm, book 19 mm, book 25 mm, book 35 mm],
     title: "Eraser on a book: grasp error against the book's thickness",
     x_label: "book thickness (mm)", y_label: "error (mm)"}
