// ROS 2 over DDS (Cyclone DDS, no rclcpp): dds_sink publishes a graph's
// frames and results on ROS 2 topics and types; dds_source subscribes to a
// depth camera's topics as ROS 2 camera drivers publish them. So a graph can
// be split across processes or machines (sensor on the wrist, analysis
// elsewhere) and any ROS 2 node can `ros2 topic echo` the result.
//
//   # the wrist: camera frames out
//   - {id: out, type: dds_sink, inputs: {depth: source/depth, imu: source/imu},
//      params: {publish: [camera, imu]}}
//   # the analysis: `graspflow run graphs/paper.yaml --input dds:/camera`
//   - {id: source, type: dds_source, params: {path: "dds:/camera"}}
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "builtin/source_nodes.h"
#include "dds/dds_bridge.h"
#include "graspflow/node.h"
#include "messages/messages.h"

namespace graspflow::sinks {

struct DdsSinkPorts {
  OptionalInput<DepthFrame> depth{"depth", "published as sensor_msgs/Image (32FC1) + CameraInfo"};
  OptionalInput<ImuSample> imu{"imu", "published as sensor_msgs/Imu"};
  OptionalInput<PointCloud> cloud{"cloud", "published as sensor_msgs/PointCloud2"};
  OptionalInput<PlaneEstimate> plane{"plane", "in the result record"};
  OptionalInput<Objects> objects{"objects", "in the result record, and as visualization_msgs/MarkerArray"};
};

class DdsSinkNode final : public SinkNode, public WithPorts<DdsSinkPorts> {
 public:
  struct Params {
    std::vector<std::string> publish{"result"};  ///< camera, imu, cloud, result
    std::int64_t domain = 0;
    std::string qos = "reliable";
    std::string camera_ns = "/camera";      ///< NS/depth/image_raw, NS/depth/camera_info, NS/imu
    std::string result_ns = "/graspflow";   ///< NS/result, NS/markers, NS/cloud
    std::string frame_id = "camera_depth_optical_frame";
    std::int64_t wait_for_subscribers = 0;  ///< before the first frame, wait for this many
    double wait_s = 10.0;
    void visit(ParamVisitor& v);
  };
  static NodeSpec spec();
  explicit DdsSinkNode(const Params& p);
  void start() override;
  void consume(const FrameRecord& record, Context& ctx) override;
  void close() override;

 private:
  Params params_;
  bool camera_ = false, imu_ = false, cloud_ = false, result_ = false;
  std::unique_ptr<dds::Writers> writers_;
};

}  // namespace graspflow::sinks

namespace graspflow::sources {

class DdsSourceNode final : public SourceNode, public WithPorts<SourcePorts> {
 public:
  struct Params {
    std::string path = "dds:/camera";  ///< dds:NAMESPACE (what --input passes)
    std::string depth_topic;           ///< "" = NAMESPACE/depth/image_raw
    std::string info_topic;            ///< "" = NAMESPACE/depth/camera_info
    std::string imu_topic;             ///< "" = NAMESPACE/imu; "none" = no IMU
    std::int64_t domain = 0;
    std::string qos = "reliable";
    std::string camera;                ///< camera file: range, noise model, imu_to_camera
    double min_range = 0.05, max_range = 10.0;  ///< without a camera file
    std::vector<double> imu_to_camera;          ///< [] = the camera file's, else the identity
    double max_imu_gap = 0.05;
    double timeout_s = 0.0;            ///< end when nothing came for this long (0 = wait)
    std::int64_t frames = 0;           ///< end after this many (0 = until the publishers leave)
    void visit(ParamVisitor& v);
  };
  static NodeSpec spec();
  static bool accepts_input(const std::string& path);
  explicit DdsSourceNode(const Params& p);
  bool pull(Context& ctx) override;
  bool paces_itself() const override { return true; }  // frames come as they are published

 private:
  Params params_;
  std::unique_ptr<dds::CameraReader> reader_;
  std::int64_t pulled_ = 0;
};

}  // namespace graspflow::sources
