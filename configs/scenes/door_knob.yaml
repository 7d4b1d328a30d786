# A door with a round knob; the hand approaches at knob height.
name: door_knob
mode: doorknob
camera: ../cameras/camboard_nano.yaml
frames: 120
trajectory: {from: [0.3, -0.85, 1.05], to: [0.33, -0.32, 1.0], look_at: [0.35, 0.0, 0.98],
             roll_deg: 8, roll_period_s: 3, tremor_mm: 0.5}
objects:
  - {type: plane, position: [0, 0, 0], normal: [0, 0, 1]}            # floor
  - {type: door, position: [0.0, 0.0, 1.0], size: [0.9, 2.0], normal: [0, -1, 0]}
  - {type: knob, name: knob, position: [0.35, 0.0, 1.0], normal: [0, -1, 0], radius: 0.028}
