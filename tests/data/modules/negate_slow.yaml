# Test module: negates its input after a jittered busy wait.
inputs:
  value: Scalar
outputs:
  result: negate/out
nodes:
  - id: slow
    type: work
    inputs: {in: $value}
    params: {micros: 20, jitter_micros: 300, seed: 5}
  - id: negate
    type: scale
    inputs: {in: slow/out}
    params: {factor: -1.0}
