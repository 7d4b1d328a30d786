// Bags the RealSense writer never makes, for realsense_bag_source's tests:
// another encoding, big-endian data, no camera_info or depth units, other
// topic names, a damaged image, IMU samples at their own rate. Plain C++17
// (odd_bags.cc is the tests' one file that sees the ROS 1 message headers).
#pragma once

#include <string>
#include <vector>

namespace graspflow::test {

struct OddBag {
  std::string depth_topic = "/device_0/sensor_0/Depth_0/image/data";
  std::string accel_topic = "/device_0/sensor_2/Accel_0/imu/data";
  std::string encoding = "mono16";  ///< mono16, 16UC1 or 32FC1 (anything else: written as such)
  bool bigendian = false;
  bool camera_info = true;
  bool depth_units = true;
  float units = 0.001f;
  int width = 4, height = 3;
  double fx = 3, fy = 3, cx = 1.5, cy = 1;
  /// Depth frames: each `width` x `height` values, metres (32FC1) or units.
  std::vector<std::vector<double>> frames;
  double frame_dt = 1.0 / 30;
  /// Accelerometer samples: (stamp, x, y, z).
  std::vector<std::vector<double>> accel;
  /// Frame index whose data is cut short (-1: none).
  int short_frame = -1;
};

/// Writes `bag` to `path`.
void write_odd_bag(const std::string& path, const OddBag& bag);
/// A bag with one std_msgs/UInt32 on /file_version and nothing else.
void write_bag_without_depth(const std::string& path);

}  // namespace graspflow::test
