#include "builtin/dds_nodes.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <thread>

#include <fmt/format.h>

#include "builtin/result_sinks.h"
#include "graspflow/config.h"
#include "graspflow/registry.h"
#include "io/camera_model.h"

namespace graspflow::dds {
namespace {
// A ROS 2 name in a namespace: "/camera" + "depth/image_raw".
std::string join_ns(const std::string& ns, const std::string& name) {
  if (ns.empty() || ns == "/") return "/" + name;
  return (ns.front() == '/' ? ns : "/" + ns) + (ns.back() == '/' ? "" : "/") + name;
}
}  // namespace
}  // namespace graspflow::dds

namespace graspflow::sinks {

using dds::join_ns;

void DdsSinkNode::Params::visit(ParamVisitor& v) {
  v.field("publish", publish,
          "what to publish: camera (NS/depth/image_raw as 32FC1 + NS/depth/camera_info), imu (NS/imu), "
          "cloud (RESULT_NS/cloud, PointCloud2), result (RESULT_NS/result, graspflow_msgs/Result, and "
          "RESULT_NS/markers, visualization_msgs/MarkerArray)");
  v.field("domain", domain, "DDS domain (ROS_DOMAIN_ID)", Limits::range(0, 232));
  v.field("qos", qos, "reliable (ROS 2's default profile) or sensor_data (best effort, keep last 5)",
          Limits::one_of({"reliable", "sensor_data"}));
  v.field("camera_ns", camera_ns, "ROS 2 namespace of the camera topics");
  v.field("result_ns", result_ns, "ROS 2 namespace of the result topics");
  v.field("frame_id", frame_id, "header.frame_id: the camera's optical frame");
  v.field("wait_for_subscribers", wait_for_subscribers,
          "when the run starts, wait until this many subscribers match every topic (nothing written "
          "before a subscriber matches reaches it)",
          Limits::range(0, 1000));
  v.field("wait_s", wait_s, "... for at most this long (s); then the run fails", Limits::range(0, 3600));
}

NodeSpec DdsSinkNode::spec() {
  return NodeSpec("dds_sink",
                  "Publishes frames and results on ROS 2 topics over DDS (Cyclone DDS, no rclcpp): "
                  "sensor_msgs/Image + CameraInfo + Imu (a split graph's camera side), PointCloud2, "
                  "graspflow_msgs/Result (the result record as JSON) and visualization_msgs/MarkerArray "
                  "(boxes and grasp points). docs/formats.md §6.")
      .state("the DDS writers")
      .example(R"(- id: ros
  type: dds_sink
  inputs: {plane: plane/plane, objects: gate/objects}
  params: {publish: [result]})");
}

DdsSinkNode::DdsSinkNode(const Params& p) : params_(p) {
  const dds::Qos qos = dds::parse_qos(p.qos);
  for (const std::string& what : p.publish) {
    if (what == "camera") camera_ = true;
    else if (what == "imu") imu_ = true;
    else if (what == "cloud") cloud_ = true;
    else if (what == "result") result_ = true;
    else throw ConfigError("dds_sink: publish '" + what + "': valid are camera, imu, cloud, result");
  }
  dds::SinkTopics topics{join_ns(p.camera_ns, "depth/image_raw"), join_ns(p.camera_ns, "depth/camera_info"),
                         join_ns(p.camera_ns, "imu"),              join_ns(p.result_ns, "cloud"),
                         join_ns(p.result_ns, "result"),           join_ns(p.result_ns, "markers")};
  writers_ = std::make_unique<dds::Writers>(static_cast<int>(p.domain), qos, std::move(topics), p.frame_id);
}

void DdsSinkNode::start() {
  writers_->prepare(camera_, imu_, cloud_, result_);
  if (params_.wait_for_subscribers <= 0) return;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(params_.wait_s);
  while (writers_->matched() < params_.wait_for_subscribers) {
    if (std::chrono::steady_clock::now() >= deadline)
      throw std::runtime_error(fmt::format("dds_sink: {} of {} subscribers after {} s (domain {})",
                                           std::max(0, writers_->matched()), params_.wait_for_subscribers,
                                           params_.wait_s, params_.domain));
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

void DdsSinkNode::consume(const FrameRecord& record, Context& ctx) {
  if (imu_)
    if (const ImuSample* s = ctx.get_if(kPorts.imu)) writers_->imu(*s, record.stamp);
  if (camera_)
    if (const DepthFrame* d = ctx.get_if(kPorts.depth)) writers_->depth(*d, record.stamp);
  if (cloud_)
    if (const PointCloud* c = ctx.get_if(kPorts.cloud)) writers_->cloud(*c, record.stamp);
  if (result_) {
    const Objects* objects = ctx.get_if(kPorts.objects);
    writers_->result(record, format_result_line(record, nullptr, ctx.get_if(kPorts.plane), objects), objects,
                     record.stamp);
  }
}

void DdsSinkNode::close() { writers_->wait_for_acks(params_.wait_s); }

GRASPFLOW_REGISTER_NODE(DdsSinkNode);

}  // namespace graspflow::sinks

namespace graspflow::sources {

namespace {
constexpr const char* kScheme = "dds:";

std::string topic_or(const std::string& topic, const std::string& ns, const std::string& name) {
  return topic.empty() ? dds::join_ns(ns.empty() ? "/camera" : ns, name) : topic;
}
}  // namespace

void DdsSourceNode::Params::visit(ParamVisitor& v) {
  v.field("path", path, "dds:NAMESPACE: the camera's ROS 2 namespace (what `--input dds:/camera` passes)");
  v.field("depth_topic", depth_topic, "depth sensor_msgs/Image (16UC1 mm or 32FC1 m); \"\" = NAMESPACE/depth/image_raw");
  v.field("info_topic", info_topic, "its sensor_msgs/CameraInfo; \"\" = NAMESPACE/depth/camera_info");
  v.field("imu_topic", imu_topic, "sensor_msgs/Imu; \"\" = NAMESPACE/imu, none = no IMU");
  v.field("domain", domain, "DDS domain (ROS_DOMAIN_ID)", Limits::range(0, 232));
  v.field("qos", qos, "reliable (ROS 2's default profile) or sensor_data (best effort, keep last 5)",
          Limits::one_of({"reliable", "sensor_data"}));
  v.field("camera", camera, "camera file for the range, noise model and imu_to_camera (CameraInfo has none)");
  v.field("min_range", min_range, "nearest valid depth (m) without a camera file", Limits::at_least(0));
  v.field("max_range", max_range, "farthest valid depth (m) without a camera file", Limits::at_least(0));
  v.field("imu_to_camera", imu_to_camera,
          "rotates the IMU's axes into the depth camera's (row-major 3x3; [] = the camera file's, else the identity)");
  v.field("max_imu_gap", max_imu_gap, "an IMU sample this near the image's stamp is its (s)", Limits::range(0, 10));
  v.field("timeout_s", timeout_s, "end the stream when no image came for this long (s; 0 = wait)",
          Limits::range(0, 1e6));
  v.field("frames", frames, "end after this many frames (0 = when the publishers leave)", Limits::at_least(0));
}

NodeSpec DdsSourceNode::spec() {
  return NodeSpec("dds_source",
                  "Depth frames from ROS 2 topics over DDS (Cyclone DDS, no rclcpp): a depth "
                  "sensor_msgs/Image (16UC1 or 32FC1), its CameraInfo and sensor_msgs/Imu, as ROS 2 "
                  "camera drivers publish them; reader for `--input dds:NAMESPACE`. The stream ends "
                  "when every publisher of the depth topic has left. docs/formats.md §6.")
      .concurrency(Concurrency::kSerial)
      .state("the DDS readers and the IMU samples waiting for their image")
      .example(R"(- id: source
  type: dds_source
  params: {path: "dds:/camera", camera: configs/cameras/realsense_d435.yaml})");
}

bool DdsSourceNode::accepts_input(const std::string& path) { return path.rfind(kScheme, 0) == 0; }

DdsSourceNode::DdsSourceNode(const Params& p) : params_(p) {
  if (!accepts_input(p.path)) throw ConfigError("dds_source: path '" + p.path + "' must begin with dds:");
  const std::string ns = p.path.substr(std::string(kScheme).size());
  dds::CameraReader::Options o;
  o.domain = static_cast<int>(p.domain);
  o.qos = dds::parse_qos(p.qos);
  o.depth_topic = topic_or(p.depth_topic, ns, "depth/image_raw");
  o.info_topic = topic_or(p.info_topic, ns, "depth/camera_info");
  o.imu_topic = p.imu_topic == "none" ? "" : topic_or(p.imu_topic, ns, "imu");
  o.max_imu_gap = p.max_imu_gap;
  if (!p.camera.empty()) {
    const CameraModel model = load_camera(p.camera);
    o.camera = model.intrinsics;
    o.imu_to_camera = model.imu.imu_to_camera;
  } else {
    o.camera.min_range = p.min_range;
    o.camera.max_range = p.max_range;
  }
  if (!(o.camera.max_range > o.camera.min_range))
    throw ConfigError(fmt::format("dds_source: max_range {} must exceed min_range {}", o.camera.max_range,
                                  o.camera.min_range));
  if (!p.imu_to_camera.empty()) {
    if (const std::string why = imu_to_camera_problem(p.imu_to_camera); !why.empty())
      throw ConfigError("dds_source: imu_to_camera: " + why);
    std::copy(p.imu_to_camera.begin(), p.imu_to_camera.end(), o.imu_to_camera.begin());
  }
  spdlog::debug("dds_source: {} (+ {}, {}) on domain {}", dds::dds_topic(o.depth_topic), dds::dds_topic(o.info_topic),
                o.imu_topic.empty() ? "no IMU" : dds::dds_topic(o.imu_topic), o.domain);
  reader_ = std::make_unique<dds::CameraReader>(std::move(o));
}

bool DdsSourceNode::pull(Context& ctx) {
  if (params_.frames > 0 && pulled_ >= params_.frames) return false;
  std::optional<dds::ReceivedFrame> f = reader_->next(params_.timeout_s);
  if (!f) {
    if (reader_->timed_out())
      spdlog::info("dds_source: no image for {} s: end of stream", params_.timeout_s);
    return false;
  }
  ++pulled_;
  ctx.arrived();
  ctx.set_stamp(f->stamp);
  if (f->imu) ctx.put(kPorts.imu, std::move(*f->imu));
  ctx.put(kPorts.depth, std::move(f->depth));
  return true;
}

GRASPFLOW_REGISTER_NODE(DdsSourceNode);

}  // namespace graspflow::sources
