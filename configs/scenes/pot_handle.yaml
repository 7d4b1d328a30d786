# A pot on a counter, its handle sticking out towards the hand; the camera
# comes in at handle height, so the handle and pot fill the view.
name: pot_handle
mode: pot_handle
camera: ../cameras/camboard_nano.yaml
frames: 120
trajectory: {from: [0.05, -0.6, 0.16], to: [0.02, -0.34, 0.13], look_at: [0.0, -0.17, 0.1],
             roll_deg: 5, tremor_mm: 0.4}
objects:
  - {type: table, size: [1.5, 0.7], height: 0.0}
  - {type: pot, name: pot, position: [0.0, 0.0, 0.0], radius: 0.1, height: 0.12,
     handle_length: 0.12, handle_yaw_deg: -90, handle_height: 0.1, reflective: true}
