# The system of the paper (Steinkamp et al., II.C-D) as a graspflow graph.
# Each depth frame becomes an organized cloud; RANSAC finds the most prominent
# plane; gravity (accelerometer) says whether it is horizontal or vertical;
# the mode gate sends the frame to exactly one analyser: tabletop, doorknob,
# pot_handle, or none. Thresholds are parameters with the paper's values.
#
#   graspflow run graphs/paper.yaml --output out/paper.jsonl
#   graspflow run graphs/paper.yaml --input out/door_knob --output out/door.jsonl
#   graspflow run graphs/paper.yaml --input tests/data/real \
#       --set source.gravity=[-0.0019,0.8213,0.5705]
name: paper
execution:
  max_in_flight: 4
  policy: block
nodes:
  - id: source
    type: sim_source
    params: {scene: configs/scenes/table_objects.yaml, seed: 1}
    # out: depth (DepthFrame), imu (ImuSample), truth (GroundTruth)

  - id: cloud
    type: range_to_cloud
    inputs: {depth: source/depth}            # DepthFrame
    # veil_deg 8: mixed pixels in depth jumps (flying pixels, stereo streaks,
    # a phone's smoothed edges) are dropped: both neighbours within 8 degrees
    # of the viewing ray, each at least 2 % of the depth away (a surface seen
    # that close to grazing gives no usable depth anyway; the CamBoard model
    # drops returns beyond 81 degrees of incidence).
    # max_range 1.0: the paper's working range. 0 takes the camera's own range
    # (its camera file or the recording's camera.yaml), so the mode is judged
    # from all it sees: a desk at 1.2 m, a door at 5 m. Not the default: with
    # a wide camera the floor 1.2-4 m away then outweighs a door 0.3-0.8 m
    # ahead (cross-sensor suite, Azure Kinect and Kinect v1 doors 100 -> 77-80 %
    # doorknob; docs/sensors.md). The analysers keep objects within the same
    # 1 m reach (max_distance) either way.
    params: {min_range: 0.05, max_range: 1.0, stride: 1, veil_deg: 8}
    # out: cloud (PointCloud, organized, invalid pixels NaN)

  - id: gravity
    type: gravity
    inputs: {imu: source/imu}                # ImuSample (optional)
    params: {smoothing: 0.3}
    # out: gravity (Gravity, unit down in the camera frame)

  - id: plane
    type: ransac_plane
    inputs: {cloud: cloud/cloud, gravity: gravity/gravity}
    # threshold 0: 2.5 sigma of the camera's depth noise at the median depth
    # (camera.yaml / camera file `depth_noise:`; the CamBoard Nano's 5 mm at
    # 30 cm gives the paper's ~12 mm), 12 mm when the camera gives no model.
    # aim_deg 15: the support the hand is heading for, not the largest plane,
    # when they differ by more than the analysers' 35 cm (a table seen with
    # the floor around it by a wide camera; docs/sensors.md).
    # iterations: at most 1000; the adaptive stop ends after ~50 when the plane
    # holds half the points, and a plane with 17 % of them (a door at 5 m) needs
    # ~1400 for 99.9 % (150 found it with 3 of 5 seeds).
    # skip_ceiling: a horizontal plane the camera is below (a shelf board's
    # underside) holds nothing for the hand; the next plane is the one (the
    # wall, and the board the jar stands on found from it).
    params: {threshold: 0, iterations: 1000, seed: 1, orientation_tolerance_deg: 15, aim_deg: 15,
             skip_ceiling: true}
    # out: plane (PlaneEstimate: normal, d, inliers, outliers, orientation)

  - id: gate
    type: mode_gate
    inputs: {plane: plane/plane, cloud: cloud/cloud, gravity: gravity/gravity}
    # Every mode competes by confidence (the paper consults the pot test only
    # without a prominent plane: `policy: fallback, fallback: [pot_handle]`);
    # a handle straight ahead wins over the counter it stands on.
    # Switching: a mode is kept 0.2 s through frames where no rule applies
    # (bridges dropouts); tabletop takes over from another mode only after 2
    # frames in a row (a pot's handle lost for a frame does not hand the
    # frame to the counter). Frames without depth (no rule can judge them: a
    # camera inside its minimum range, Kinect-class 40-50 cm, in the last part
    # of a reach) keep the mode 3 s: the final 45 cm at a slow reach's
    # 0.15 m/s. README, "Switching".
    params: {policy: confidence, hold_s: 0.2, blind_hold_s: 3.0}
    modes:
      # A plane is prominent when outliers/inliers < max_ratio (the paper's rule;
      # it gives no value: 6 keeps a table 80 % hidden, ratio ~5, as it reports),
      # its inliers span >= min_span (12 cm) and bend <= max_curvature (6.5 /m,
      # a pot's side measures 7-20).
      tabletop:                              # prominent horizontal plane
        params: {max_ratio: 6.0}
        switching: {confirm_frames: 2}
        subgraph: modes/tabletop.yaml
        inputs: {imu: source/imu}
      doorknob:                              # prominent vertical plane
        params: {max_ratio: 6.0}
        subgraph: modes/doorknob.yaml
        inputs: {imu: source/imu}
      pot_handle:                            # elongated unsupported cluster; confidence: near the camera axis
        params: {min_height: 0.05}
        subgraph: modes/pot_handle.yaml        # its `handle` input: the rule's evidence
        inputs: {imu: source/imu}
    # A subgraph's inputs bind by name to its rule's evidence, else to the
    # gate's inputs. out: tabletop, doorknob, pot_handle, none (GateDecision,
    # exactly one per frame); objects (Objects, from whichever branch ran:
    # the branches' shared output, merged; absent on 'none' frames)

  - id: results
    type: jsonl_sink                          # docs/formats.md §2, every frame, in order
    inputs: {plane: plane/plane, objects: gate/objects}
    params: {path: out/paper.jsonl}

  - id: overlay
    type: overlay_png                         # Fig. 1-style PNGs every 10th frame
    inputs: {cloud: cloud/cloud, plane: plane/plane, objects: gate/objects}
    params: {dir: out/overlay, every: 10, scale: 3}

  - id: console
    type: console_sink
