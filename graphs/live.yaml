# The paper's pipeline on a live Kinect v1 (or Xtion-class camera libfreenect
# drives) with its accelerometer: graphs/paper.yaml with the camera as its
# source. A live camera does not wait: the newest frame is taken and frames
# the graph has no room for are dropped (and counted).
#
#   graspflow run graphs/live.yaml --output out/live.jsonl
#   graspflow devices                                     # what is connected
# Without a camera, through libfreenect's replay library and a dump:
#   graspflow record configs/scenes/table_objects.yaml --camera configs/cameras/kinect_v1.yaml \
#       --format fakenect --out out/kinect_dump
#   FAKENECT_PATH=out/kinect_dump LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/fakenect \
#       graspflow run graphs/live.yaml --output out/live.jsonl
name: live
base: paper.yaml
execution: {policy: latest}
nodes:
  - id: source
    type: freenect_source
    # device: index among the connected cameras (or serial: "..."); camera:
    # intrinsics, 0.4-4 m range and noise model of a Kinect v1.
    params: {device: 0, camera: configs/cameras/kinect_v1.yaml}
set:
  results.path: out/live.jsonl
