# Doorknob analyser: knobs and levers protruding from the vertical plane.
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
    # outer: grasp the knob, not its stem. surface_share: a flat strip whose
    # plane goes on outside the analysed volume (the floor at the door's foot)
    # is not a handle.
    params: {min_height: 0.015, max_height: 0.15, max_gap: 0.02, min_points: 20,
             outer: true, surface_share: 0.8}
  - id: track
    type: track_objects                 # stable ids across frames ('id' in the JSONL)
    # smooth: true filters the grasp points (3x less jitter on the paper suite,
    # but 0.5-3 mm more error on the precise sequences: README, "Tracking")
    params: {smooth: false}
    inputs: {objects: segment/objects, cloud: $cloud, imu: $imu}
