# Exports a PointCloud as `objects`: clashes with graphs/modes/tabletop.yaml's
# Objects `objects` when both are branches of one gate.
inputs:
  depth: DepthFrame
outputs:
  objects: c/cloud
nodes:
  - id: c
    type: range_to_cloud
    inputs: {depth: $depth}
