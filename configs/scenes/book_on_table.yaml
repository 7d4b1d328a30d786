# A book on a table: its cover is a second plane 2.5 cm above the table
# (the paper separates stacked planes from 1.9 cm).
name: book_on_table
mode: tabletop
camera: ../cameras/camboard_nano.yaml
frames: 90
trajectory: {from: [0.0, -0.5, 0.55], to: [0.0, -0.22, 0.3], look_at: [0.0, 0.0, 0.0], tremor_mm: 0.3}
support: table        # ground truth reports the share of it hidden
objects:
  - {type: table, name: table, size: [1.2, 0.8], height: 0.0}
  - {type: box, name: book, size: [0.24, 0.17, 0.025], position: [0.0, 0.0, 0.0125], yaw_deg: 8}
  - {type: box, name: eraser, size: [0.15, 0.05, 0.025], position: [0.0, 0.0, 0.0375], yaw_deg: 30, graspable: true}
