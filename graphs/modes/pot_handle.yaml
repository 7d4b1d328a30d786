# Pot-handle analyser: the elongated cluster's axes, box and grasp points.
inputs:
  cloud: PointCloud
  plane: PlaneEstimate
  gravity: Gravity
outputs:
  objects: handle/objects       # Objects
nodes:
  - id: handle
    type: handle_object
    inputs: {cloud: $cloud, plane: $plane, gravity: $gravity}
    params: {min_height: 0.05}
