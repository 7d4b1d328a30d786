# A pot on a counter, its handle over the counter: the hand comes from the
# front and above, going for the handle, from ~37 to ~17 cm. The counter fills
# most of the view and is the prominent plane, so the paper's rule (the pot
# test only without a prominent plane) says tabletop; the frame is a pot
# handle's. With the gate's `policy: confidence` the handle straight ahead
# wins over the counter.
name: pot_on_counter
mode: pot_handle
camera: ../cameras/camboard_nano.yaml
frames: 60
trajectory: {from: [0.0, -0.24, 0.32], to: [0.06, -0.10, 0.19], look_at: [0.11, 0.04, 0.1],
             roll_deg: 5, tremor_mm: 0.4}
support: counter
objects:
  - {type: plane, position: [0, 0, -0.9], normal: [0, 0, 1]}        # floor, out of range
  - {type: table, name: counter, size: [1.5, 0.6], position: [0.0, 0.2, 0.0], height: 0.0}
  - {type: pot, name: pot, position: [0.0, 0.15, 0.0], radius: 0.1, height: 0.12,
     handle_length: 0.12, handle_yaw_deg: -45, handle_height: 0.1, reflective: true}
