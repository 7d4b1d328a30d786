# A shelf with boards and a few items: horizontal planes with clutter.
name: shelf
mode: tabletop
camera: ../cameras/camboard_nano.yaml
frames: 90
trajectory: {from: [0.0, -0.7, 0.75], to: [0.0, -0.3, 0.62], look_at: [0.0, 0.15, 0.5], tremor_mm: 0.4}
objects:
  - {type: shelf, position: [0.0, 0.0, 0.0], size: [0.8, 0.3, 1.2], boards: 3}
  - {type: box, name: jar, size: [0.08, 0.08, 0.12], position: [-0.1, 0.15, 0.67], graspable: true}
  - {type: cylinder, name: can, radius: 0.035, height: 0.11, position: [0.12, 0.12, 0.665], graspable: true}
