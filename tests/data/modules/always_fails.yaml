# Test module: fails on every frame it runs.
inputs:
  value: Scalar
nodes:
  - id: boom
    type: fault
    inputs: {in: $value}
    params: {every: 1}
