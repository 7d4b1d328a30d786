# Cross-sensor suite (issue 10): the paper's scenes rendered by every camera
# model, each with its own noise and artefacts (configs/cameras/*.yaml,
# docs/sensors.md: structured-light shadows and disparity steps, stereo
# fattening and streaks, ToF multipath and flying pixels, phone smoothing),
# evaluated with the one graph the paper uses, told only what each
# recording's camera.yaml says:
#
#   graspflow eval --suite configs/eval/sensors.yaml --report DIR
#
# Every scene sequence is recorded once per camera ("NAME @ CAMERA"), every
# second frame. Cameras whose near limit is beyond part of a scene's
# approach (Kinect v1 from 40 cm, Azure Kinect from 25 cm, the phone from
# 20 cm) see nothing there: no rule can judge those frames, the gate keeps
# its mode through them (blind_hold_s), and they count as decided; no figure
# is adjusted for them. No `expect` yet: the targets (mode accuracy >= 0.99,
# recall and precision >= 0.95, grasp error median <= 5 mm on boxes and
# levers) are not all reached; docs/results_sensors.md has today's figures.
name: sensors
graph: ../../graphs/paper.yaml
seed: 3
cameras: [../cameras/camboard_nano.yaml, ../cameras/pmd_224x172.yaml, ../cameras/kinect_v1.yaml,
          ../cameras/realsense_d435.yaml, ../cameras/azure_kinect_wfov.yaml, ../cameras/phone_lidar.yaml]
sequences:
  - {name: desk, scene: ../scenes/table_objects.yaml, every: 2}
  - {name: crowded table, scene: ../scenes/crowded_table.yaml, every: 2}
  - {name: occlusion 60 %, scene: ../scenes/sweeps/occlusion_60.yaml, every: 2}
  - {name: book 25 mm, scene: ../scenes/sweeps/book_25mm.yaml, every: 2}
  - {name: eraser, scene: ../scenes/eraser_topdown.yaml, every: 2}
  - {name: door knob, scene: ../scenes/door_knob.yaml, every: 2}
  - {name: door lever, scene: ../scenes/door_lever.yaml, every: 2}
  - {name: cabinet pull, scene: ../scenes/cabinet_pull.yaml, every: 2}
  - {name: keypad, scene: ../scenes/keypad.yaml, every: 2}
  - {name: pot on a counter, scene: ../scenes/pot_on_counter.yaml, every: 2}
  - {name: pot handle, scene: ../scenes/pot_handle.yaml, every: 2}
  - {name: shelf, scene: ../scenes/shelf.yaml, every: 2}
