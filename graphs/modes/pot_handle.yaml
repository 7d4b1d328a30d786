# Pot-handle analyser: the handle's axes, box and grasp points. The handle
# itself was found by the pot_handle rule while the gate scored the frame; it
# arrives as the rule's evidence (`handle`), so it is not searched for twice.
inputs:
  cloud: PointCloud
  handle: HandleCandidate       # the pot_handle rule's evidence
outputs:
  objects: handle/objects       # Objects
nodes:
  - id: handle
    type: handle_object
    inputs: {cloud: $cloud, handle: $handle}
