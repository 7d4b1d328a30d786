# Tabletop analyser for 640x480 frames 0.5-2 m away: objects are thousands of
# points, and the floor noise needs a higher minimum height.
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
    # Graspable candidates: hand-sized (<= 40 cm), within 1.3 m, not cut by the border.
    params: {min_height: 0.03, max_height: 0.6, max_gap: 0.03, min_points: 400,
             max_extent: 0.4, max_distance: 1.3, border_margin: 10}
  - id: track
    type: track_objects                 # stable ids across frames ('id' in the JSONL)
    # smooth: true filters the grasp points (3x less jitter on the paper suite,
    # but 0.5-3 mm more error on the precise sequences: README, "Tracking")
    params: {smooth: false}
    inputs: {objects: segment/objects, cloud: $cloud, imu: $imu}
