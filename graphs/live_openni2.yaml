# The paper's pipeline on a live OpenNI2 camera (PrimeSense Carmine, Asus
# Xtion, Orbbec Astra): graphs/live.yaml with openni2_source. OpenNI2 gives
# no IMU: gravity comes from an accelerometer file (TUM layout, the device
# clock's stamps) or, for a camera held still, a fixed reading.
#
#   graspflow devices                                   # what OpenNI2 sees
#   graspflow run graphs/live_openni2.yaml --set 'source.accel=[0, -9.81, 0]'
#   graspflow run graphs/paper.yaml --input walk.oni    # a recording: every frame
name: live_openni2
base: live.yaml
nodes:
  - id: source
    type: openni2_source
    # path: '' = the first device (or openni2:URI as `graspflow devices`
    # lists it); camera: intrinsics, range and noise (Xtion-class structured
    # light, as a Kinect v1).
    params: {path: "", camera: configs/cameras/kinect_v1.yaml}
set:
  results.path: out/live_openni2.jsonl
