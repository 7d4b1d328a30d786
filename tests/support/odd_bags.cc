// C++17: the ROS 1 message headers do not compile as C++20.
#include "support/odd_bags.h"

#include <rosbag/bag.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <std_msgs/Float32.h>
#include <std_msgs/UInt32.h>

#include <cstdint>
#include <cstring>

namespace graspflow::test {

void write_odd_bag(const std::string& path, const OddBag& o) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  const ros::Time t0(1e-6);
  std_msgs::UInt32 version;
  version.data = 3;
  bag.write("/file_version", t0, version);
  if (o.depth_units) {
    std_msgs::Float32 u;
    u.data = o.units;
    bag.write("/device_0/sensor_0/option/Depth Units/value", t0, u);
  }
  if (o.camera_info) {
    sensor_msgs::CameraInfo info;
    info.width = static_cast<std::uint32_t>(o.width);
    info.height = static_cast<std::uint32_t>(o.height);
    info.K = {o.fx, 0, o.cx, 0, o.fy, o.cy, 0, 0, 1};
    bag.write("/device_0/sensor_0/Depth_0/info/camera_info", t0, info);
  }
  for (const auto& a : o.accel) {
    sensor_msgs::Imu m;
    m.header.stamp = ros::Time(a[0]);
    m.linear_acceleration.x = a[1];
    m.linear_acceleration.y = a[2];
    m.linear_acceleration.z = a[3];
    bag.write(o.accel_topic, ros::Time(a[0] + 1e-6), m);
  }
  const bool f32 = o.encoding == "32FC1";
  for (std::size_t i = 0; i < o.frames.size(); ++i) {
    sensor_msgs::Image img;
    const double stamp = static_cast<double>(i) * o.frame_dt;
    img.header.stamp = ros::Time(stamp);
    img.width = static_cast<std::uint32_t>(o.width);
    img.height = static_cast<std::uint32_t>(o.height);
    img.encoding = o.encoding;
    img.is_bigendian = o.bigendian ? 1 : 0;
    const std::size_t bytes = f32 ? 4 : 2;
    img.step = static_cast<std::uint32_t>(bytes * static_cast<std::size_t>(o.width));
    img.data.resize(img.step * static_cast<std::size_t>(o.height));
    for (std::size_t k = 0; k < o.frames[i].size() && k * bytes < img.data.size(); ++k) {
      if (f32) {
        const float z = static_cast<float>(o.frames[i][k]);
        std::memcpy(img.data.data() + 4 * k, &z, 4);
      } else {
        const auto raw = static_cast<std::uint16_t>(o.frames[i][k]);
        std::memcpy(img.data.data() + 2 * k, &raw, 2);
      }
    }
    if (static_cast<int>(i) == o.short_frame) img.data.resize(img.data.size() / 2);
    bag.write(o.depth_topic, ros::Time(stamp + 1e-6), img);
  }
  bag.close();
}

void write_bag_without_depth(const std::string& path) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  std_msgs::UInt32 version;
  version.data = 3;
  bag.write("/file_version", ros::Time(1e-6), version);
  bag.close();
}

}  // namespace graspflow::test
