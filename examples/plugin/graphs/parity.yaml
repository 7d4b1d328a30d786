# Uses the example plug-in: values are split by parity; odd ones are clamped.
# Build the plug-in first (see ../CMakeLists.txt); the path below is relative
# to this file.
plugins: [../../../build/_example_plugin/libgraspflow_example_plugin.so]
nodes:
  - id: source
    type: scalar_source
    params: {values: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]}
  - id: gate
    type: mode_gate
    inputs: {value: source/value}            # Scalar
    modes:
      even: {rule: parity, params: {remainder: 0}}
      odd:
        rule: parity
        params: {remainder: 1}
        subgraph: odd.yaml
        inputs: {value: source/value}
