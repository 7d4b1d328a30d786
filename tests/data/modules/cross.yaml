# Test module (invalid on purpose when bound to another branch's output).
inputs:
  value: Scalar
nodes:
  - id: cross
    type: scale
    inputs: {in: $value}
