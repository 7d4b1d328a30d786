# A crowded kitchen table: objects hide 21-57 % of the table top in view (median
# 31 %, measured: ground truth support_hidden); supports (tray, book, board) carry
# some of the objects.
name: crowded_table
mode: tabletop
camera: ../cameras/camboard_nano.yaml
frames: 120
trajectory: {from: [0.0, -0.55, 0.55], to: [0.0, -0.25, 0.33], look_at: [0.0, 0.02, 0.0],
             roll_deg: 4, tremor_mm: 0.4}
support: table        # ground truth reports the share of it hidden
objects:
  - {type: table, name: table, size: [1.2, 0.8], height: 0.0}
  - {type: box, name: cereal, size: [0.2, 0.07, 0.28], position: [-0.2, 0.12, 0.14], graspable: true}
  - {type: box, name: tray, size: [0.32, 0.22, 0.02], position: [0.04, 0.02, 0.01]}
  - {type: cylinder, name: bottle, radius: 0.035, height: 0.24, position: [0.22, 0.1, 0.12], graspable: true}
  - {type: cylinder, name: mug, radius: 0.04, height: 0.1, position: [0.0, -0.03, 0.07], graspable: true}
  - {type: box, name: butter, size: [0.1, 0.06, 0.05], position: [0.12, -0.07, 0.045], graspable: true}
  - {type: box, name: book, size: [0.22, 0.16, 0.03], position: [-0.16, -0.08, 0.015], yaw_deg: 10}
  - {type: cylinder, name: plate, radius: 0.12, height: 0.015, position: [0.2, -0.15, 0.0075]}
  - {type: box, name: board, size: [0.3, 0.2, 0.02], position: [-0.05, 0.22, 0.01]}
  - {type: sphere, name: apple, radius: 0.04, position: [-0.02, 0.12, 0.06], graspable: true}
