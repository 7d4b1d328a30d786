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
    # smooth: the centroid and grasp points filtered; plane_motion: the camera's
    # motion along the support's normal read from the plane (a robust refit of
    # it; not from an oblique or curved plane), so a reach that speeds up is
    # followed, not trailed. Paper suite: grasp jitter 2.2 -> 0.6 mm, median
    # error 13.7 -> 13.5 mm (README, "Tracking")
    params: {smooth: true, plane_motion: true}
    inputs: {objects: handle/objects, cloud: $cloud, imu: $imu, plane: $plane}
