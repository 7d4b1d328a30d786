# A keypad on a wall (microwave / door keypad): a vertical plane with a grid
# of small raised keys.
name: keypad
mode: doorknob
camera: ../cameras/camboard_nano.yaml
frames: 90
trajectory: {from: [0.0, -0.6, 1.3], to: [0.0, -0.2, 1.25], look_at: [0.0, 0.0, 1.2], tremor_mm: 0.4}
objects:
  - {type: door, name: wall, position: [0.0, 0.0, 1.2], size: [1.5, 1.5], normal: [0, -1, 0]}
  - {type: keypad, name: keypad, position: [0.0, -0.001, 1.2], normal: [0, -1, 0], rows: 4, cols: 3}
