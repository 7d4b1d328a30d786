# "high" branch of graphs/demo.yaml: runs only on frames the gate sends here.
inputs:
  value: Scalar            # the gated value
outputs:
  result: total/sum        # Scalar: running sum of doubled values
nodes:
  - id: double
    type: scale
    inputs: {in: $value}   # Scalar
    params: {factor: 2.0}
  - id: analyse
    type: work             # stands in for an analyser's cost
    inputs: {in: double/out}
    params: {micros: 200, jitter_micros: 100, seed: 1}
  - id: total
    type: running_sum      # serial: keeps state
    inputs: {in: analyse/out}
