# Pot-handle analyser: the handle's axes, box and grasp points. The handle
# itself was found by the pot_handle rule while the gate scored the frame; it
# arrives as the rule's evidence (`handle`), so it is not searched for twice.
inputs:
  cloud: PointCloud
  imu: ImuSample?               # optional: the gyroscope, for the tracker (source/imu)
  handle: HandleCandidate       # the pot_handle rule's evidence
  plane: PlaneEstimate?         # optional: the counter, for the tracker (the camera's motion)
outputs:
  objects: track/objects       # Objects
nodes:
  - id: handle
    type: handle_object
    inputs: {cloud: $cloud, handle: $handle}
  - id: track
    type: track_objects                 # stable ids across frames ('id' in the JSONL)
    # smooth: true filters the grasp points (3x less jitter on the paper suite,
    # but 0.5-3 mm more error on the precise sequences: README, "Tracking")
    params: {smooth: false}
    inputs: {objects: handle/objects, cloud: $cloud, imu: $imu, plane: $plane}
