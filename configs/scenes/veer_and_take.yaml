# Intent: the hand heads for one object and veers to another. Two boxes on a
# table 30 cm apart; the hand's path bends: it first heads for the near box
# ("passed") and comes within 20 cm of it, then, 40 cm from the far box
# ("taken"), turns to it and reaches it (a smooth curve through the `via`
# point). The camera looks between them
# throughout, so the box nearest the optical axis is not always the taken one.
# Ground truth `target`: taken (graspflow eval scores intent on the frames
# within 30 cm of it).
name: veer_and_take
mode: tabletop
camera: ../cameras/camboard_nano.yaml
frames: 90
target: taken
trajectory: {from: [-0.08, -0.5, 0.42], via: [0.0, -0.16, 0.16], to: [0.27, 0.0, 0.13],
             look_at: [0.15, 0.05, 0.0], tremor_mm: 0.4}
objects:
  - {type: table, name: table, size: [1.2, 0.8], height: 0.0}
  - {type: box, name: passed, size: [0.09, 0.06, 0.05], position: [0.0, 0.0, 0.025], yaw_deg: 20, graspable: true}
  - {type: box, name: taken, size: [0.08, 0.06, 0.05], position: [0.30, 0.10, 0.025], yaw_deg: -10, graspable: true}
