// ROS 2 over DDS without rclcpp: graspflow's messages to and from the ROS 2
// types (nodes/dds/ros2_msgs.idl) on Cyclone DDS, the middleware ROS 2
// Humble's rmw_cyclonedds uses. A ROS 2 topic /camera/depth/image_raw is the
// DDS topic rt/camera/depth/image_raw; its type sensor_msgs::msg::dds_::Image_.
//
// The conversions (ImageData, camera_info_*) are plain functions, testable
// without DDS; Writers and CameraReader hold the DDS entities.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "graspflow/node.h"
#include "messages/messages.h"

namespace graspflow::dds {

/// ROS 2's QoS profiles: "reliable" (the default profile: reliable, keep all
/// while a subscriber lags) and "sensor_data" (best effort, keep last 5).
enum class Qos { kReliable, kSensorData };
Qos parse_qos(const std::string& name);  ///< throws ConfigError naming the valid names

/// A ROS 2 topic name ("/camera/depth" or "camera/depth") as its DDS topic: "rt/camera/depth".
std::string dds_topic(const std::string& ros_topic);

/// builtin_interfaces/Time from seconds, and back (nanosecond resolution).
struct Stamp {
  std::int32_t sec = 0;
  std::uint32_t nanosec = 0;
};
Stamp to_stamp(double seconds);
double from_stamp(const Stamp& s);

/// The content of a sensor_msgs/Image.
struct ImageData {
  std::uint32_t width = 0, height = 0, step = 0;
  std::string encoding;
  bool bigendian = false;
  std::vector<std::uint8_t> data;
};
/// A depth frame as 32FC1 metres, an invalid pixel (depth 0 or a flag) NaN:
/// lossless for everything graspflow reads from a frame.
ImageData encode_depth(const DepthFrame& f);
/// 16UC1 / mono16 (millimetres, ROS's convention for 16-bit depth; 0 invalid)
/// or 32FC1 (metres; NaN, inf, 0 invalid), either byte order. Throws
/// std::runtime_error naming what is wrong (encoding, step, size).
DepthFrame decode_depth(const ImageData& image, const CameraIntrinsics& camera);

/// sensor_msgs/CameraInfo's K (row-major 3x3) for the intrinsics, and back
/// (fx, fy, cx, cy, width, height; range and noise are not in CameraInfo).
std::array<double, 9> camera_k(const CameraIntrinsics& c);
/// Throws std::runtime_error when K is not a pinhole matrix (fx, fy <= 0 or not finite).
void apply_camera_k(const std::array<double, 9>& k, std::uint32_t width, std::uint32_t height,
                    CameraIntrinsics& c);

struct SinkTopics {
  std::string depth, camera_info, imu, cloud, result, markers;
};

/// The writers of one dds_sink; each created on first use. Messages carry
/// `frame_id` (the camera's optical frame) and the frame's stamp.
class Writers {
 public:
  Writers(int domain, Qos qos, SinkTopics topics, std::string frame_id);
  ~Writers();
  Writers(const Writers&) = delete;
  Writers& operator=(const Writers&) = delete;

  void depth(const DepthFrame& f, double stamp);  ///< Image (32FC1) and its CameraInfo
  void imu(const ImuSample& s, double stamp);
  void cloud(const PointCloud& c, double stamp);  ///< PointCloud2: x, y, z float32, organized, NaN invalid
  /// The result record (docs/formats.md §2) and MarkerArray: a box (CUBE) per
  /// object, its two grasp points (SPHERE_LIST), after a DELETEALL.
  void result(const FrameRecord& record, const std::string& json, const Objects* objects, double stamp);
  /// Subscribers matched on every writer made so far (-1 before any).
  int matched() const;
  /// Blocks until every subscriber acknowledged what was written (reliable), or timeout_s.
  void wait_for_acks(double timeout_s);
  /// Creates the writers for these kinds now (so subscribers can match before the first frame).
  void prepare(bool depth, bool imu, bool cloud, bool result);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A depth image with the camera info and IMU sample paired to it.
struct ReceivedFrame {
  DepthFrame depth;
  std::optional<ImuSample> imu;
  double stamp = 0.0;
};

/// Subscribes to a depth Image, its CameraInfo and an Imu topic.
class CameraReader {
 public:
  struct Options {
    int domain = 0;
    Qos qos = Qos::kReliable;
    std::string depth_topic, info_topic, imu_topic;  ///< ROS 2 names; imu empty = none
    CameraIntrinsics camera;   ///< range and noise (and intrinsics until a CameraInfo arrives)
    Mat3 imu_to_camera{1, 0, 0, 0, 1, 0, 0, 0, 1};
    double max_imu_gap = 0.05;  ///< an IMU sample this near the image's stamp (s)
    double pair_wait = 0.2;     ///< wait this long for the image's CameraInfo and IMU sample (s)
  };
  explicit CameraReader(Options o);
  ~CameraReader();
  CameraReader(const CameraReader&) = delete;
  CameraReader& operator=(const CameraReader&) = delete;

  /// The next depth image; nullopt when its publishers have all left after
  /// one was seen (end of stream) or nothing came for `timeout_s` (<= 0:
  /// wait for ever). Throws std::runtime_error on an image that cannot be
  /// decoded (the frame fails, the stream goes on).
  std::optional<ReceivedFrame> next(double timeout_s);
  bool timed_out() const { return timed_out_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  bool timed_out_ = false;
};

}  // namespace graspflow::dds
