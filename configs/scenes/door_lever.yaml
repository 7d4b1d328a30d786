# A door with a lever handle.
name: door_lever
mode: doorknob
camera: ../cameras/camboard_nano.yaml
frames: 120
trajectory: {from: [0.25, -0.85, 1.08], to: [0.3, -0.3, 1.02], look_at: [0.32, 0.0, 1.0],
             roll_deg: 6, tremor_mm: 0.5}
objects:
  - {type: plane, position: [0, 0, 0], normal: [0, 0, 1]}
  - {type: door, position: [0.0, 0.0, 1.0], size: [0.9, 2.0], normal: [0, -1, 0]}
  - {type: lever, name: lever, position: [0.37, 0.0, 1.0], normal: [0, -1, 0], side: -1}
