# Test module: a required input fed from an optional module input.
inputs:
  value: Scalar
  extra: Scalar?
outputs:
  result: sum/sum
nodes:
  - id: sum
    type: add
    inputs: {a: $extra, b: $value}
