# A branch that reads its rule's evidence: `inside` is not bound by the mode
# entry; it binds to the scalar_band rule's output of that name.
inputs:
  inside: Scalar
outputs:
  result: copy/out
nodes:
  - id: copy
    type: scale
    inputs: {in: $inside}
    params: {factor: 1.0}
