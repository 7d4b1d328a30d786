# Intent: the hand passes one object and takes another. Two boxes on a table;
# the hand moves in a straight line for the far one (the mug-sized box
# "taken"), while the wrist camera looks between the two, so the box nearest
# the optical axis is not always the one the hand goes for. The line of motion
# runs through the taken box's top; the reach stops 14 cm short of it.
# Ground truth `target`: taken (graspflow eval scores intent on the frames
# within 30 cm of it).
name: pass_and_take
mode: tabletop
camera: ../cameras/camboard_nano.yaml
frames: 90
target: taken
trajectory: {from: [-0.25, -0.35, 0.45], to: [0.07, -0.03, 0.13], look_at: [0.05, 0.03, 0.0],
             tremor_mm: 0.4}
objects:
  - {type: table, name: table, size: [1.2, 0.8], height: 0.0}
  - {type: box, name: passed, size: [0.09, 0.06, 0.05], position: [0.0, 0.0, 0.025], yaw_deg: 20, graspable: true}
  - {type: box, name: taken, size: [0.08, 0.06, 0.05], position: [0.15, 0.05, 0.025], yaw_deg: -10, graspable: true}
