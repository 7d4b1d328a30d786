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
    # max_extent 1.0: nothing a hand grasps on a door is longer than the
    # door is wide (a panic bar spans ~0.9 m); a wide camera sees the floor
    # in front of the door as a strip 2-2.6 m long, 1 cm thick, within the
    # analysed 15 cm.
    # min_height 0: the plane's inlier band (2.5 sigma of the camera's noise at
    # the door's depth, or measured), not a fixed 1.5 cm: a cabinet's pull 7 mm
    # proud is found by an active-stereo camera at 30 cm (cross-sensor suite,
    # cabinet pull: RealSense D435 0 -> 88.9 % recall) and stays inside a ToF
    # camera's band (CamBoard: 12-20 mm), as it must
    # min_points 8: enough for a box; the smallest handle is an area
    # (plane_objects min_area, 3.5 cm^2 of pixel footprint, the same at any
    # resolution and range): a knob 80 cm away is 15-25 points at 160x120
    # (paper suite: knob recall 72.5 -> 100 %, lever 60.8 -> 85 %). The
    # tabletop keeps 25: there, 8 lets pieces of occluded clutter through
    # (crowded table precision 91 -> 72 %)
    # relief: inside the band, what stands out of the door over 1 cm patches
    # by 4 times the patches' own spread (the frame's noise after the filter)
    # and 3 mm (README, "relief"): the 7 mm pull by ToF cameras whose band
    # swallows it (cross-sensor suite, pmd 0 -> 97.8 % recall)
    params: {relief: true, min_height: 0, max_height: 0.15, max_gap: 0.02, min_points: 8,
             outer: true, surface_share: 0.8, max_extent: 1.0, max_distance: 1.0}   # within reach
  - id: track
    type: track_objects                 # stable ids across frames ('id' in the JSONL)
    # smooth: the centroid and grasp points filtered; plane_motion: the camera's
    # motion along the support's normal read from the plane (a robust refit of
    # it; not from an oblique or curved plane), so a reach that speeds up is
    # followed, not trailed. Paper suite: grasp jitter 2.2 -> 0.6 mm, median
    # error 13.7 -> 13.5 mm (README, "Tracking")
    params: {smooth: true, plane_motion: true}
    inputs: {objects: segment/objects, cloud: $cloud, imu: $imu, plane: $plane}
