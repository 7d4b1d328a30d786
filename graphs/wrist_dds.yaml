# The wrist half of a split graph: the camera's frames out over DDS as ROS 2
# topics (sensor_msgs/Image 32FC1, CameraInfo, Imu under /camera), for the
# analysis to run in another process or on another machine:
#
#   graspflow run graphs/wrist_dds.yaml                       # here, the camera
#   graspflow run graphs/paper.yaml --input dds:/camera \
#       --set source.camera=configs/cameras/camboard_nano.yaml  # there, the analysis
#
# Any ROS 2 node sees the same topics (`ros2 topic echo /camera/imu`). The
# sink waits for one subscriber before the first frame (reliable QoS keeps
# every frame for it), and at the end until it acknowledged every frame.
name: wrist_dds
execution:
  max_in_flight: 4
  policy: block
nodes:
  - id: source
    type: sim_source
    params: {scene: configs/scenes/table_objects.yaml, seed: 1}
  - id: out
    type: dds_sink
    inputs: {depth: source/depth, imu: source/imu}
    params: {publish: [camera, imu], camera_ns: /camera, wait_for_subscribers: 1, wait_s: 30}
