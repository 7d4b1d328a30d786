# Test module: `extra` is optional ("Scalar?"); `sum` adds it when bound.
inputs:
  value: Scalar
  extra: Scalar?
outputs:
  result: sum/sum
nodes:
  - id: sum
    type: add
    inputs: {a: $value, b: $extra}
