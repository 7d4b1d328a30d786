# Test module: a jittery parallel node, then a running sum (serial, stateful)
# behind it: the sum must still see the branch's frames in frame order.
inputs:
  value: Scalar
nodes:
  - id: busy
    type: work
    inputs: {in: $value}
    params: {micros: 0, jitter_micros: 60}
  - id: total
    type: running_sum
    inputs: {in: busy/out}
