# The paper's grasp-accuracy experiment (Fig. 7): a whiteboard eraser
# approached from straight above, 80 cm down to 20 cm.
name: eraser_topdown
mode: tabletop
camera: ../cameras/camboard_nano.yaml
frames: 120
trajectory: {from: [0.0, 0.0, 0.8], to: [0.0, 0.0, 0.2], look_at: [0.0, 0.0, 0.0], tremor_mm: 0.3}
support: table        # ground truth reports the share of it hidden
objects:
  - {type: table, name: table, size: [1.2, 0.8], height: 0.0}
  - {type: box, name: eraser, size: [0.15, 0.05, 0.025], position: [0.0, 0.0, 0.0125], graspable: true}
