# Inspects a depth source: per frame, the fraction of valid pixels and the
# median depth, written to the result stream. Runs on the simulator by
# default, or on any recording:
#
#   graspflow run graphs/inspect.yaml --output out/inspect.jsonl
#   graspflow run graphs/inspect.yaml --input out/door_knob --output out/inspect.jsonl
#   graspflow run graphs/inspect.yaml --input tests/data/real --set source.gravity=[0,0.82,0.57]
name: inspect
nodes:
  - id: source
    type: sim_source
    params: {scene: configs/scenes/door_knob.yaml, seed: 1}
    # out: depth (DepthFrame), imu (ImuSample), truth (GroundTruth)
  - id: stats
    type: depth_stats
    inputs: {depth: source/depth}       # DepthFrame
    # out: valid_fraction, mean_depth, median_depth (Scalar)
  - id: results
    type: jsonl_sink
    inputs: {value: stats/median_depth} # Scalar, written as "value"
    params: {path: out/inspect.jsonl}
  - id: console
    type: console_sink
