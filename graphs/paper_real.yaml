# graphs/paper.yaml tuned for the real 640x480 Kinect-class frames of
# tests/data/real (0.5-2.1 m away, no IMU): wider range, the 1.5 cm plane
# threshold of their README, object sizes in points for 640x480.
#
#   graspflow run graphs/paper_real.yaml
#   graspflow run graphs/paper_real.yaml --input tests/data/real/frame_20121214T142255.814212.pcd \
#       --set source.gravity=[-0.0693,0.6900,0.7205]
#
# The system of the paper (Steinkamp et al., II.C-D) as a graspflow graph.
# Each depth frame becomes an organized cloud; RANSAC finds the most prominent
# plane; gravity (accelerometer) says whether it is horizontal or vertical;
# the mode gate sends the frame to exactly one analyser: tabletop, doorknob,
# pot_handle, or none. Thresholds are parameters with the paper's values.
#
name: paper_real
execution:
  max_in_flight: 4
  policy: block
nodes:
  - id: source
    type: pcd_source
    params: {path: tests/data/real/milk_cartoon_all_small_clorox.pcd,
             gravity: [-0.0019, 0.8213, 0.5705]}   # the floor normal, from the data's README
    # out: depth (DepthFrame), imu (ImuSample from the gravity parameter)

  - id: cloud
    type: range_to_cloud
    inputs: {depth: source/depth}            # DepthFrame
    params: {min_range: 0.3, max_range: 3.0, stride: 1}
    # out: cloud (PointCloud, organized, invalid pixels NaN)

  - id: gravity
    type: gravity
    inputs: {imu: source/imu}                # ImuSample (optional)
    params: {smoothing: 0.3}
    # out: gravity (Gravity, unit down in the camera frame)

  - id: plane
    type: ransac_plane
    inputs: {cloud: cloud/cloud, gravity: gravity/gravity}
    params: {threshold: 0.015, iterations: 150, seed: 1, orientation_tolerance_deg: 15}
    # out: plane (PlaneEstimate: normal, d, inliers, outliers, orientation)

  - id: gate
    type: mode_gate
    inputs: {plane: plane/plane, cloud: cloud/cloud, gravity: gravity/gravity}
    # Switching: a mode is kept 0.2 s through frames where no rule applies
    # (bridges dropouts); tabletop takes over from another mode only after 2
    # frames in a row (a pot's handle lost for a frame does not hand the
    # frame to the counter). README, "Switching".
    params: {policy: confidence, hold_s: 0.2}
    modes:
      tabletop:                              # prominent horizontal plane
        params: {max_ratio: 6.0}
        switching: {confirm_frames: 2}
        subgraph: modes/tabletop_far.yaml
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
    params: {path: out/paper_real.jsonl}

  - id: overlay
    type: overlay_png                         # Fig. 1-style PNGs every 10th frame
    inputs: {cloud: cloud/cloud, plane: plane/plane, objects: gate/objects}
    params: {dir: out/overlay_real, every: 1, scale: 1}

  - id: console
    type: console_sink
