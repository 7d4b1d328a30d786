# Test module: doubles its input.
inputs:
  value: Scalar
outputs:
  result: double/out
nodes:
  - id: double
    type: scale
    inputs: {in: $value}
    params: {factor: 2.0}
