# A pot near the front edge of a counter, its handle sticking out over the edge
# (below it: the floor, out of range). The last 30 cm of the reach: the hand
# comes from the front left, a little below handle height, so the pot and its
# handle fill the view and the counter is seen at a grazing angle. (From farther
# away the counter is the prominent plane and the paper's rule says tabletop.)
name: pot_handle
mode: pot_handle
camera: ../cameras/camboard_nano.yaml
frames: 120
trajectory: {from: [-0.06, -0.32, 0.085], to: [0.01, -0.19, 0.08], look_at: [0.11, -0.08, 0.1],
             roll_deg: 5, tremor_mm: 0.4}
objects:
  - {type: plane, position: [0, 0, -0.9], normal: [0, 0, 1]}        # floor, out of range
  - {type: table, size: [1.5, 0.3], position: [0.0, 0.05, 0.0], height: 0.0}   # front edge y = -0.1
  - {type: pot, name: pot, position: [0.0, 0.03, 0.0], radius: 0.1, height: 0.12,
     handle_length: 0.12, handle_yaw_deg: -45, handle_height: 0.1, reflective: true}
