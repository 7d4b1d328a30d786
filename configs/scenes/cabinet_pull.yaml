# A wall cabinet's door with a bar pull nearly flush (its front 7 mm proud, on
# two 2 mm feet), the wall 35 cm behind and the floor out of range: the last
# 35 cm of a reach for a handle that stands out of the door by less than a
# ToF camera's noise band at 1 m, and by several times an active-stereo
# camera's at 30 cm (issue 10: real cabinet handles 3-8 mm proud were never
# found). Mode doorknob; the pull is graded.
name: cabinet_pull
mode: doorknob
camera: ../cameras/camboard_nano.yaml
frames: 90
trajectory: {from: [0.2, -0.6, 1.3], to: [0.14, -0.25, 1.24], look_at: [0.12, 0.0, 1.2],
             roll_deg: 4, tremor_mm: 0.4}
objects:
  - {type: plane, position: [0, 0, 0], normal: [0, 0, 1]}                   # floor
  - {type: plane, position: [0, 0.35, 0], normal: [0, -1, 0]}               # wall behind the cabinets
  - {type: door, name: left_door, position: [-0.23, 0.0, 1.5], size: [0.45, 0.7], normal: [0, -1, 0]}
  - {type: door, name: right_door, position: [0.23, 0.0, 1.5], size: [0.45, 0.7], normal: [0, -1, 0]}
  - {type: pull, name: pull, position: [0.12, 0.0, 1.2], normal: [0, -1, 0], length: 0.16, depth: 0.005,
     offset: 0.002}
