# Tabletop: a box, a mug-sized cylinder and a ball on a table; the hand
# approaches from the front and above. World: metres, z up, table top at z = 0.
name: table_objects
mode: tabletop
camera: ../cameras/camboard_nano.yaml
frames: 120
trajectory: {from: [0.0, -0.62, 0.5], to: [0.0, -0.28, 0.26], look_at: [0.0, 0.0, 0.0],
             roll_deg: 6, roll_period_s: 2.5, tremor_mm: 0.4, tremor_hz: 8}
support: table        # ground truth reports the share of it hidden
objects:
  - {type: plane, position: [0, 0, -0.75], normal: [0, 0, 1]}        # floor
  - {type: table, name: table, size: [1.2, 0.8], height: 0.0}
  - {type: box, name: box, size: [0.06, 0.12, 0.08], position: [0.0, 0.0, 0.04], yaw_deg: 15, graspable: true}
  - {type: cylinder, name: mug, radius: 0.04, height: 0.1, position: [0.14, 0.06, 0.05], graspable: true}
  - {type: sphere, name: ball, radius: 0.035, position: [-0.14, 0.04, 0.035], graspable: true}
