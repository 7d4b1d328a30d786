// RealSense recordings: ROS 1 bags in the layout librealsense writes
// (rs-record, the RealSense Viewer; "ROS-bag file format" v3), read and
// written with Debian's rosbag_storage (librosbag-storage-dev) and the ROS 1
// message types (libsensor-msgs-dev).
//
// Topics used (N: an index; the first depth stream unless one is named):
//   /device_N/sensor_N/Depth_N/image/data          sensor_msgs/Image: "mono16" or
//                                                  "16UC1" (units below), "32FC1" (metres)
//   /device_N/sensor_N/Depth_N/info/camera_info    sensor_msgs/CameraInfo: size, K
//   /device_N/sensor_N/option/Depth Units/value    std_msgs/Float32: metres per unit
//                                                  (absent: 0.001, librealsense's default)
//   /device_N/sensor_N/Accel_N/imu/data            sensor_msgs/Imu: linear_acceleration
//   /device_N/sensor_N/Gyro_N/imu/data             sensor_msgs/Imu: angular_velocity
// Stamps are the messages' header stamps (the device's clock). Each depth
// frame takes the accelerometer and gyroscope samples nearest to its stamp
// (either side) within a gap; the IMU streams are read alongside the depth,
// a window at a time, so a long recording is never held in memory.
//
// This header is plain C++17 (the ROS 1 message headers do not compile as
// C++20: std::allocator<void>::rebind); realsense_bag.cc is the one file
// that sees rosbag.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace graspflow::sources {

/// The topic names of one recording's streams ("" = not in the bag).
struct BagStreams {
  std::string depth, camera_info, depth_units, accel, gyro;
};

/// What the bag says about the depth camera.
struct BagCamera {
  bool has_intrinsics = false;  ///< a camera_info message was found
  int width = 0, height = 0;
  double fx = 0, fy = 0, cx = 0, cy = 0;
  bool has_units = false;       ///< a Depth Units option was found
  double depth_units = 0.001;   ///< metres per depth unit
};

/// One depth frame and the IMU samples nearest to it.
struct BagFrame {
  double stamp = 0;            ///< header stamp (s, device clock)
  int width = 0, height = 0;
  std::vector<float> depth;    ///< metres, row-major; 0 = no depth
  std::optional<std::array<double, 3>> accel;  ///< m/s^2, the IMU's axes
  double accel_stamp = 0;
  std::optional<std::array<double, 3>> gyro;   ///< rad/s, the IMU's axes
  std::uint64_t index = 0;     ///< 0-based depth message number
};

/// Which streams to read; "" = found by the layout above.
struct BagTopics {
  std::string depth, accel, gyro;
  bool imu = true;               ///< read the accelerometer and gyroscope at all
  double max_imu_gap = 0.05;     ///< s: samples farther from a frame are not its
};

class RealsenseBagReader {
 public:
  /// Opens the bag; throws std::runtime_error naming the file when it is not
  /// a readable bag or holds no depth stream (listing the topics it has).
  RealsenseBagReader(const std::string& path, const BagTopics& topics);
  ~RealsenseBagReader();
  RealsenseBagReader(const RealsenseBagReader&) = delete;
  RealsenseBagReader& operator=(const RealsenseBagReader&) = delete;

  const BagStreams& streams() const;
  const BagCamera& camera() const;
  std::uint64_t frames() const;  ///< depth messages in the bag
  /// The next depth frame, false at the end. A message that cannot be
  /// decoded throws std::runtime_error naming it (the reader moves past it).
  bool next(BagFrame& out);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Writes a bag in the layout above (file version 3, device 0: depth on
/// sensor 0 as "mono16" with the given units, accelerometer and gyroscope on
/// sensor 2), as a D435i recording does.
class RealsenseBagWriter {
 public:
  /// Creates `path` (which must not exist). depth_units: metres per unit.
  RealsenseBagWriter(const std::string& path, const BagCamera& camera);
  ~RealsenseBagWriter();
  RealsenseBagWriter(const RealsenseBagWriter&) = delete;
  RealsenseBagWriter& operator=(const RealsenseBagWriter&) = delete;
  /// One depth frame (metres, 0 = none; width x height) at `stamp` (s).
  /// Values are stored as round(z x (1 / units)), clamped to 1..65535, as
  /// a TUM PNG with depth_scale 1 / units stores them.
  void add_depth(double stamp, const std::vector<float>& depth_m);
  void add_accel(double stamp, const std::array<double, 3>& specific_force);
  void add_gyro(double stamp, const std::array<double, 3>& rate);
  /// Closes the bag; throws when it could not be written.
  void finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace graspflow::sources
