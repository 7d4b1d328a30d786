# Test module: a running sum (serial, stateful).
inputs:
  value: Scalar
nodes:
  - id: total
    type: running_sum
    inputs: {in: $value}
