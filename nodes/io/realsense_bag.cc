// Built as C++17 (see realsense_bag.h): include nothing of graspflow's that
// needs C++20.
#include "io/realsense_bag.h"

#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Float32.h>
#include <std_msgs/UInt32.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <deque>
#include <filesystem>
#include <stdexcept>

namespace graspflow::sources {

namespace {

std::runtime_error bag_error(const std::string& path, const std::string& what) {
  return std::runtime_error(path + ": " + what);
}

double seconds(const ros::Time& t) { return t.toSec(); }

// Topic names of librealsense's layout, matched by hand (std::regex trips
// GCC 12's -Wmaybe-uninitialized under the sanitizers).
std::vector<std::string> split_topic(const std::string& topic) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (start <= topic.size()) {
    const std::size_t end = topic.find('/', start);
    parts.push_back(topic.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return parts;
}

/// "device_12" with stem "device_": the stem and then only digits.
bool numbered(const std::string& part, const std::string& stem) {
  if (part.size() <= stem.size() || part.compare(0, stem.size(), stem) != 0) return false;
  return std::all_of(part.begin() + static_cast<std::ptrdiff_t>(stem.size()), part.end(),
                     [](char c) { return c >= '0' && c <= '9'; });
}

/// "/device_N/sensor_N/KIND_N/TAIL" (tail: "image/data", "imu/data").
bool stream_topic(const std::string& topic, const std::string& kind, const std::string& tail) {
  const std::vector<std::string> p = split_topic(topic);
  const std::vector<std::string> t = split_topic(tail);
  if (p.size() != 4 + t.size() || !p[0].empty() || !numbered(p[1], "device_") || !numbered(p[2], "sensor_") ||
      !numbered(p[3], kind + "_"))
    return false;
  return std::equal(t.begin(), t.end(), p.begin() + 4);
}

/// "/device_0/sensor_0/Depth_0/image/data" -> "/device_0/sensor_0" ("" when not that layout).
std::string sensor_prefix(const std::string& topic) {
  const std::vector<std::string> p = split_topic(topic);
  if (p.size() < 4 || !p[0].empty() || !numbered(p[1], "device_") || !numbered(p[2], "sensor_")) return "";
  return "/" + p[1] + "/" + p[2];
}

/// "/device_0/sensor_0/Depth_0/image/data" -> "/device_0/sensor_0/Depth_0".
std::string stream_prefix(const std::string& topic) {
  const auto cut = topic.rfind("/image/data");
  return cut == std::string::npos ? std::string() : topic.substr(0, cut);
}

/// One IMU stream read a window at a time, in bag order.
class ImuStream {
 public:
  ImuStream(rosbag::Bag& bag, const std::string& topic, bool accel)
      : view_(bag, rosbag::TopicQuery(topic)), it_(view_.begin()), topic_(topic), accel_(accel) {}

  /// The sample nearest to `t` within `gap`; reads on until past t + gap and
  /// forgets what lies before t - gap.
  std::optional<std::pair<double, std::array<double, 3>>> nearest(double t, double gap) {
    while (it_ != view_.end() && (window_.empty() || window_.back().first <= t + gap)) {
      sensor_msgs::Imu::ConstPtr m;
      try {
        m = it_->instantiate<sensor_msgs::Imu>();
      } catch (const std::exception&) {
        m = nullptr;  // a damaged sample is skipped: the IMU has hundreds per second
      }
      ++it_;
      if (!m) continue;
      const geometry_msgs::Vector3& v = accel_ ? m->linear_acceleration : m->angular_velocity;
      if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) continue;
      window_.push_back({seconds(m->header.stamp), {v.x, v.y, v.z}});
    }
    while (window_.size() > 1 && window_.front().first < t - gap) window_.pop_front();
    const std::pair<double, std::array<double, 3>>* best = nullptr;
    for (const auto& s : window_)
      if (!best || std::abs(s.first - t) < std::abs(best->first - t)) best = &s;
    if (!best || std::abs(best->first - t) > gap) return std::nullopt;
    return *best;
  }
  const std::string& topic() const { return topic_; }

 private:
  rosbag::View view_;
  rosbag::View::iterator it_;
  std::string topic_;
  bool accel_;
  std::deque<std::pair<double, std::array<double, 3>>> window_;
};

}  // namespace

struct RealsenseBagReader::Impl {
  std::string path;
  BagTopics topics;
  rosbag::Bag bag;
  BagStreams streams;
  BagCamera camera;
  std::uint64_t frames = 0;
  std::uint64_t next_index = 0;
  std::unique_ptr<rosbag::View> depth_view;
  rosbag::View::iterator depth_it;
  std::unique_ptr<ImuStream> accel, gyro;
};

RealsenseBagReader::RealsenseBagReader(const std::string& path, const BagTopics& topics)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.path = path;
  m.topics = topics;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw bag_error(path, "does not exist");
  if (!std::filesystem::is_regular_file(path, ec)) throw bag_error(path, "is not a file");
  try {
    m.bag.open(path, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    throw bag_error(path, std::string("not a readable ROS 1 bag (") + e.what() +
                              "); a recording cut short has no index at its end: ROS 1's `rosbag reindex` "
                              "rebuilds it");
  }
  // The streams, by the RealSense layout or as named.
  std::vector<std::pair<std::string, std::string>> all;  // topic, type
  try {
    rosbag::View everything(m.bag);
    for (const rosbag::ConnectionInfo* c : everything.getConnections())
      if (std::find(all.begin(), all.end(), std::make_pair(c->topic, c->datatype)) == all.end())
        all.emplace_back(c->topic, c->datatype);
  } catch (const std::exception& e) {
    throw bag_error(path, std::string("cannot read its index (") + e.what() + ")");
  }
  std::sort(all.begin(), all.end());
  auto type_of = [&](const std::string& topic) -> std::string {
    for (const auto& [t, type] : all)
      if (t == topic) return type;
    return "";
  };
  auto first_matching = [&](const std::string& kind, const std::string& tail, const std::string& type) {
    for (const auto& [t, ty] : all)
      if (ty == type && stream_topic(t, kind, tail)) return t;
    return std::string();
  };
  auto listing = [&] {
    std::string s;
    for (const auto& [t, ty] : all) s += (s.empty() ? "" : ", ") + t + " (" + ty + ")";
    return s.empty() ? std::string("none") : s;
  };
  if (!topics.depth.empty()) {
    if (type_of(topics.depth) != "sensor_msgs/Image")
      throw bag_error(path, "no sensor_msgs/Image topic '" + topics.depth + "'; its topics: " + listing());
    m.streams.depth = topics.depth;
  } else {
    m.streams.depth = first_matching("Depth", "image/data", "sensor_msgs/Image");
    if (m.streams.depth.empty())
      throw bag_error(path, "no depth stream (a sensor_msgs/Image topic /device_N/sensor_N/Depth_N/image/data, "
                            "as librealsense records; or name one with depth_topic); its topics: " +
                                listing());
  }
  const std::string stream = stream_prefix(m.streams.depth);
  const std::string sensor = sensor_prefix(m.streams.depth);
  if (!stream.empty() && type_of(stream + "/info/camera_info") == "sensor_msgs/CameraInfo")
    m.streams.camera_info = stream + "/info/camera_info";
  if (!sensor.empty() && type_of(sensor + "/option/Depth Units/value") == "std_msgs/Float32")
    m.streams.depth_units = sensor + "/option/Depth Units/value";
  if (topics.imu) {
    auto imu_topic = [&](const std::string& named, const char* kind) -> std::string {
      if (!named.empty()) {
        if (type_of(named) != "sensor_msgs/Imu")
          throw bag_error(path, "no sensor_msgs/Imu topic '" + named + "'; its topics: " + listing());
        return named;
      }
      return first_matching(kind, "imu/data", "sensor_msgs/Imu");
    };
    m.streams.accel = imu_topic(topics.accel, "Accel");
    m.streams.gyro = imu_topic(topics.gyro, "Gyro");
  }
  try {
    if (!m.streams.camera_info.empty()) {
      rosbag::View v(m.bag, rosbag::TopicQuery(m.streams.camera_info));
      for (const rosbag::MessageInstance& msg : v) {
        if (auto info = msg.instantiate<sensor_msgs::CameraInfo>()) {
          m.camera.has_intrinsics = true;
          m.camera.width = static_cast<int>(info->width);
          m.camera.height = static_cast<int>(info->height);
          m.camera.fx = info->K[0];
          m.camera.fy = info->K[4];
          m.camera.cx = info->K[2];
          m.camera.cy = info->K[5];
          break;
        }
      }
    }
    if (!m.streams.depth_units.empty()) {
      rosbag::View v(m.bag, rosbag::TopicQuery(m.streams.depth_units));
      for (const rosbag::MessageInstance& msg : v) {
        if (auto u = msg.instantiate<std_msgs::Float32>()) {
          if (!(std::isfinite(u->data) && u->data > 0 && u->data < 1))
            throw bag_error(path, m.streams.depth_units + " is " + std::to_string(u->data) +
                                      ": metres per depth unit must be in (0, 1)");
          m.camera.has_units = true;
          m.camera.depth_units = u->data;
          break;
        }
      }
    }
    m.depth_view = std::make_unique<rosbag::View>(m.bag, rosbag::TopicQuery(m.streams.depth));
    m.frames = m.depth_view->size();
    m.depth_it = m.depth_view->begin();
    if (!m.streams.accel.empty()) m.accel = std::make_unique<ImuStream>(m.bag, m.streams.accel, true);
    if (!m.streams.gyro.empty()) m.gyro = std::make_unique<ImuStream>(m.bag, m.streams.gyro, false);
  } catch (const std::runtime_error&) {
    throw;
  } catch (const std::exception& e) {
    throw bag_error(path, std::string("cannot read (") + e.what() + ")");
  }
}

RealsenseBagReader::~RealsenseBagReader() = default;

const BagStreams& RealsenseBagReader::streams() const { return impl_->streams; }
const BagCamera& RealsenseBagReader::camera() const { return impl_->camera; }
std::uint64_t RealsenseBagReader::frames() const { return impl_->frames; }

bool RealsenseBagReader::next(BagFrame& out) {
  Impl& m = *impl_;
  if (m.depth_it == m.depth_view->end()) return false;
  const std::uint64_t index = m.next_index++;
  const std::string where = m.path + ": " + m.streams.depth + " message " + std::to_string(index);
  sensor_msgs::Image::ConstPtr img;
  try {
    img = m.depth_it->instantiate<sensor_msgs::Image>();
  } catch (const std::exception& e) {
    ++m.depth_it;
    throw std::runtime_error(where + ": cannot be decoded (" + e.what() + ")");
  }
  ++m.depth_it;
  if (!img) throw std::runtime_error(where + ": not a sensor_msgs/Image");
  const std::string& enc = img->encoding;
  const bool u16 = enc == "mono16" || enc == "16UC1";
  const bool f32 = enc == "32FC1";
  if (!u16 && !f32)
    throw std::runtime_error(where + ": encoding '" + enc + "'; a depth image is mono16, 16UC1 or 32FC1");
  const std::size_t bytes = u16 ? 2 : 4;
  const std::size_t w = img->width, h = img->height;
  if (w == 0 || h == 0 || w > 16384 || h > 16384)
    throw std::runtime_error(where + ": size " + std::to_string(w) + "x" + std::to_string(h));
  if (img->step < w * bytes || img->data.size() < static_cast<std::size_t>(img->step) * h)
    throw std::runtime_error(where + ": " + std::to_string(img->data.size()) + " bytes for " + std::to_string(w) +
                             "x" + std::to_string(h) + " " + enc + " with row step " + std::to_string(img->step));
  if (img->is_bigendian)
    throw std::runtime_error(where + ": big-endian data (is_bigendian 1) is not supported");
  if (m.camera.has_intrinsics && (static_cast<int>(w) != m.camera.width || static_cast<int>(h) != m.camera.height))
    throw std::runtime_error(where + ": image is " + std::to_string(w) + "x" + std::to_string(h) +
                             " but camera_info says " + std::to_string(m.camera.width) + "x" +
                             std::to_string(m.camera.height));
  out.index = index;
  out.stamp = seconds(img->header.stamp);
  out.width = static_cast<int>(w);
  out.height = static_cast<int>(h);
  out.depth.assign(w * h, 0.0f);
  const float units = static_cast<float>(m.camera.depth_units);
  for (std::size_t v = 0; v < h; ++v) {
    const std::uint8_t* row = img->data.data() + v * img->step;
    for (std::size_t u = 0; u < w; ++u) {
      float z;
      if (u16) {
        std::uint16_t raw;
        std::memcpy(&raw, row + u * 2, 2);
        z = static_cast<float>(raw) * units;
      } else {
        std::memcpy(&z, row + u * 4, 4);
        if (!std::isfinite(z) || z < 0) z = 0;
      }
      out.depth[v * w + u] = z;
    }
  }
  out.accel.reset();
  out.gyro.reset();
  if (m.accel)
    if (auto s = m.accel->nearest(out.stamp, m.topics.max_imu_gap)) {
      out.accel = s->second;
      out.accel_stamp = s->first;
    }
  if (m.gyro)
    if (auto s = m.gyro->nearest(out.stamp, m.topics.max_imu_gap)) out.gyro = s->second;
  return true;
}

// ------------------------------------------------------------------ writer

struct RealsenseBagWriter::Impl {
  std::string path;
  BagCamera camera;
  double scale = 1000.0;  ///< depth units per metre
  rosbag::Bag bag;
  std::uint32_t seq = 0;
  bool open = false;
};

namespace {
constexpr const char* kDepthTopic = "/device_0/sensor_0/Depth_0/image/data";
constexpr const char* kInfoTopic = "/device_0/sensor_0/Depth_0/info/camera_info";
constexpr const char* kUnitsTopic = "/device_0/sensor_0/option/Depth Units/value";
constexpr const char* kAccelTopic = "/device_0/sensor_2/Accel_0/imu/data";
constexpr const char* kGyroTopic = "/device_0/sensor_2/Gyro_0/imu/data";
/// Bag time must be > 0: ros::Time(0) is "no time" to rosbag.
ros::Time bag_time(double stamp) { return ros::Time(std::max(stamp, 0.0) + 1e-6); }
}  // namespace

RealsenseBagWriter::RealsenseBagWriter(const std::string& path, const BagCamera& camera)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.path = path;
  m.camera = camera;
  if (!(camera.depth_units > 0 && camera.depth_units < 1))
    throw bag_error(path, "depth units must be in (0, 1) m");
  if (camera.width <= 0 || camera.height <= 0) throw bag_error(path, "the camera has no size");
  m.scale = 1.0 / camera.depth_units;
  std::error_code ec;
  if (std::filesystem::exists(path, ec)) throw bag_error(path, "exists; a bag is never overwritten");
  try {
    m.bag.open(path, rosbag::bagmode::Write);
    m.open = true;
    const ros::Time t0 = bag_time(0);
    std_msgs::UInt32 version;
    version.data = 3;
    m.bag.write("/file_version", t0, version);
    std_msgs::Float32 units;
    units.data = static_cast<float>(camera.depth_units);
    m.bag.write(kUnitsTopic, t0, units);
    sensor_msgs::CameraInfo info;
    info.header.stamp = t0;
    info.header.frame_id = "Depth";
    info.width = static_cast<std::uint32_t>(camera.width);
    info.height = static_cast<std::uint32_t>(camera.height);
    info.distortion_model = "plumb_bob";
    info.D.assign(5, 0.0);
    info.K = {camera.fx, 0, camera.cx, 0, camera.fy, camera.cy, 0, 0, 1};
    info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    info.P = {camera.fx, 0, camera.cx, 0, 0, camera.fy, camera.cy, 0, 0, 0, 1, 0};
    m.bag.write(kInfoTopic, t0, info);
  } catch (const std::exception& e) {
    throw bag_error(path, std::string("cannot write (") + e.what() + ")");
  }
}

RealsenseBagWriter::~RealsenseBagWriter() {
  if (impl_->open) {
    try {
      impl_->bag.close();
    } catch (...) {
    }
  }
}

void RealsenseBagWriter::add_depth(double stamp, const std::vector<float>& depth_m) {
  Impl& m = *impl_;
  const std::size_t w = static_cast<std::size_t>(m.camera.width), h = static_cast<std::size_t>(m.camera.height);
  if (depth_m.size() != w * h)
    throw bag_error(m.path, std::to_string(depth_m.size()) + " depth values for a " + std::to_string(w) + "x" +
                                std::to_string(h) + " camera");
  sensor_msgs::Image img;
  img.header.seq = m.seq++;
  img.header.stamp = ros::Time(std::max(stamp, 0.0));
  img.header.frame_id = "Depth";
  img.width = static_cast<std::uint32_t>(w);
  img.height = static_cast<std::uint32_t>(h);
  img.encoding = "mono16";
  img.is_bigendian = 0;
  img.step = static_cast<std::uint32_t>(w * 2);
  img.data.resize(w * h * 2);
  for (std::size_t k = 0; k < w * h; ++k) {
    const float z = depth_m[k];
    std::uint16_t raw = 0;
    if (std::isfinite(z) && z > 0)
      raw = static_cast<std::uint16_t>(std::clamp(std::round(static_cast<double>(z) * m.scale), 1.0, 65535.0));
    std::memcpy(img.data.data() + 2 * k, &raw, 2);
  }
  try {
    m.bag.write(kDepthTopic, bag_time(stamp), img);
  } catch (const std::exception& e) {
    throw bag_error(m.path, std::string("cannot write (") + e.what() + ")");
  }
}

namespace {
void write_imu(rosbag::Bag& bag, const std::string& path, const char* topic, double stamp,
               const std::array<double, 3>& v, bool accel) {
  sensor_msgs::Imu msg;
  msg.header.stamp = ros::Time(std::max(stamp, 0.0));
  msg.header.frame_id = accel ? "Accel" : "Gyro";
  msg.orientation_covariance[0] = -1;  // no orientation, as librealsense writes
  geometry_msgs::Vector3& out = accel ? msg.linear_acceleration : msg.angular_velocity;
  out.x = v[0];
  out.y = v[1];
  out.z = v[2];
  try {
    bag.write(topic, bag_time(stamp), msg);
  } catch (const std::exception& e) {
    throw bag_error(path, std::string("cannot write (") + e.what() + ")");
  }
}
}  // namespace

void RealsenseBagWriter::add_accel(double stamp, const std::array<double, 3>& f) {
  write_imu(impl_->bag, impl_->path, kAccelTopic, stamp, f, true);
}
void RealsenseBagWriter::add_gyro(double stamp, const std::array<double, 3>& w) {
  write_imu(impl_->bag, impl_->path, kGyroTopic, stamp, w, false);
}

void RealsenseBagWriter::finish() {
  Impl& m = *impl_;
  if (!m.open) return;
  try {
    m.open = false;
    m.bag.close();
  } catch (const std::exception& e) {
    throw bag_error(m.path, std::string("cannot finish (") + e.what() + ")");
  }
  std::error_code ec;
  if (std::filesystem::file_size(m.path, ec) == 0 || ec) throw bag_error(m.path, "was not written");
}

}  // namespace graspflow::sources
