# Tabletop analyser: objects resting on the horizontal plane.
inputs:
  cloud: PointCloud
  plane: PlaneEstimate
outputs:
  objects: segment/objects      # Objects
nodes:
  - id: segment
    type: plane_objects
    inputs: {cloud: $cloud, plane: $plane}
    # min_height 0: the plane's inlier band (points within it are the plane)
    params: {min_height: 0, max_height: 0.35, max_gap: 0.02, min_points: 25}
