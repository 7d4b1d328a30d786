# "low" branch of graphs/demo.yaml: runs only on frames the gate sends here.
inputs:
  value: Scalar
outputs:
  result: negate/out       # Scalar
nodes:
  - id: negate
    type: scale
    inputs: {in: $value}
    params: {factor: -1.0}
  - id: analyse
    type: work
    inputs: {in: negate/out}
    params: {micros: 300, seed: 2}
