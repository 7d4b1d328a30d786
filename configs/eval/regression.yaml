# The graph-level regression suite run by ctest (tests/eval_test.cc): every
# mode of graphs/paper.yaml on short recordings (every 6th frame), with floors
# on the figures and golden figures in tests/data/golden/regression.json.
# Regenerate the golden file after an intended change with
#   graspflow eval --suite configs/eval/regression.yaml --report tests/data/golden
#   mv tests/data/golden/report.json tests/data/golden/regression.json
name: regression
graph: ../../graphs/paper.yaml
seed: 9
sequences:
  - {name: eraser, scene: ../scenes/eraser_topdown.yaml, every: 6,
     expect: {accuracy: 1.0, recall: 0.95, grasp_median_mm: 5}}
  - {name: crowded, scene: ../scenes/crowded_table.yaml, every: 6, expect: {accuracy: 1.0, recall: 0.9}}
  - {name: lever, scene: ../scenes/door_lever.yaml, every: 6, expect: {accuracy: 1.0, grasp_median_mm: 7}}
  - {name: knob, scene: ../scenes/door_knob.yaml, every: 6, expect: {accuracy: 1.0, grasp_median_mm: 15}}
  - {name: pot, scene: ../scenes/pot_handle.yaml, every: 6, expect: {accuracy: 0.9, grasp_median_mm: 20}}
  - {name: occlusion80, scene: ../scenes/sweeps/occlusion_80.yaml, every: 3, expect: {accuracy: 0.9}}
  - {name: shelf, scene: ../scenes/shelf.yaml, every: 6, expect: {accuracy: 1.0, recall: 0.9}}
  - {name: book25, scene: ../scenes/sweeps/book_25mm.yaml, every: 2, expect: {accuracy: 1.0, grasp_median_mm: 10}}
  - {name: changes, scene: ../scenes/table_objects.yaml, then: [../scenes/door_lever.yaml, ../scenes/pot_handle.yaml],
     every: 6, expect: {accuracy: 0.85}}
