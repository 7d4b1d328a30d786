# The demo graph: a noisy sine goes through a mode gate. Frames whose value
# is high run the "high" branch, low values the "low" branch, values near
# zero go to "none". It shows every framework feature the paper graph uses:
# a source, a gate with plug-in mode rules, mode subgraphs, sinks, profiling.
#
#   graspflow run graphs/demo.yaml --output out/demo.jsonl --trace out/demo_trace.json
name: demo
execution:
  max_in_flight: 4
  policy: block          # recorded data: every frame processed
  threads: 0             # one per core
nodes:
  - id: source
    type: scalar_source
    params: {count: 600, amplitude: 1.0, period: 120, noise_std: 0.05, seed: 7}
    # out: value (Scalar)

  - id: smooth
    type: scale
    inputs: {in: source/value}          # Scalar
    params: {factor: 1.0}
    # out: out (Scalar)

  - id: gate
    type: mode_gate
    inputs: {value: smooth/out}         # Scalar, read by both rules
    params: {min_confidence: 0.0}
    modes:
      high:
        rule: scalar_band
        params: {min: 0.25, softness: 0.3}
        subgraph: modes/demo_high.yaml  # its input `value` binds to the gate's, by name
      low:
        rule: scalar_band
        params: {max: -0.25, softness: 0.3}
        subgraph: modes/demo_low.yaml
    # out: high, low, none (GateDecision) — exactly one per frame;
    # high.inside, low.inside (Scalar): the chosen rule's evidence;
    # result (Scalar): the branches' shared output, whichever ran

  - id: results
    type: jsonl_sink
    inputs: {value: smooth/out}         # Scalar
    params: {path: out/demo.jsonl}

  - id: console
    type: console_sink
