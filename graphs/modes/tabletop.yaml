# Tabletop analyser: objects resting on the horizontal plane.
inputs:
  cloud: PointCloud
  imu: ImuSample?               # optional: the gyroscope, for the tracker (source/imu)
  plane: PlaneEstimate
outputs:
  objects: track/objects      # Objects
nodes:
  - id: segment
    type: plane_objects
    inputs: {cloud: $cloud, plane: $plane}
    # min_height 0: the plane's inlier band (points within it are the plane)
    # wall_flatness 0.25: a vertical sheet (thinnest spread <= 0.25 of the
    # middle one) along the support's edge is a wall (a tote's, a bin's), not
    # an object; the visible arc of a mug or a bottle is ~0.45, a box seen with
    # its top more, and a board standing on the table has table all round it
    # max_distance 1.0: the paper's working range, a reaching hand's 1 m;
    # what lies farther (the camera may see to 4 m) is out of reach, not an object
    params: {min_height: 0, max_height: 0.35, max_gap: 0.02, min_points: 25, wall_flatness: 0.25, beyond_share: 1.0, low_join: true,
             max_distance: 1.0}
  - id: track
    type: track_objects                 # stable ids across frames ('id' in the JSONL)
    # smooth: the centroid and grasp points filtered; plane_motion: the camera's
    # motion along the support's normal read from the plane (a robust refit of
    # it; not from an oblique or curved plane), so a reach that speeds up is
    # followed, not trailed. Paper suite: grasp jitter 2.2 -> 0.6 mm, median
    # error 13.7 -> 13.5 mm (README, "Tracking")
    params: {smooth: true, plane_motion: true}
    inputs: {objects: segment/objects, cloud: $cloud, imu: $imu, plane: $plane}
