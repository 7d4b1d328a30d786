# Mode subgraph of parity.yaml: clamps odd values to [0, 5].
inputs:
  value: Scalar
outputs:
  result: clamp/out          # Scalar
nodes:
  - id: clamp
    type: clamp              # from the plug-in
    inputs: {in: $value}
    params: {lo: 0, hi: 5}
