#include "dds/dds_bridge.h"

#include <dds/dds.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <deque>
#include <limits>
#include <map>
#include <mutex>
#include <stdexcept>
#include <thread>

#include <fmt/format.h>

#include "graspflow/config.h"
#include "ros2_msgs.h"

namespace graspflow::dds {

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr int32_t kReliableDepth = 64;  ///< samples a reliable reader or writer holds

[[noreturn]] void fail(const std::string& what, dds_return_t rc) {
  throw std::runtime_error(fmt::format("DDS: {}: {}", what, dds_strretcode(rc < 0 ? -rc : rc)));
}
dds_entity_t check(dds_entity_t e, const std::string& what) {
  if (e < 0) fail(what, e);
  return e;
}

bool host_is_big_endian() {
  const std::uint16_t one = 1;
  std::uint8_t first = 0;
  std::memcpy(&first, &one, 1);
  return first == 0;
}

// One participant per domain and process, shared by every sink and source
// (a participant is a discovery endpoint: one is what ROS 2 makes per process).
class Participants {
 public:
  static dds_entity_t get(int domain) {
    static Participants all;
    std::lock_guard lock(all.mutex_);
    auto& p = all.by_domain_[domain];
    if (p == 0) p = check(dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr),
                          fmt::format("cannot join domain {}", domain));
    return p;
  }

 private:
  ~Participants() {
    for (const auto& [d, p] : by_domain_) dds_delete(p);
  }
  std::mutex mutex_;
  std::map<int, dds_entity_t> by_domain_;
};

dds_qos_t* make_qos(Qos q) {
  dds_qos_t* qos = dds_create_qos();
  if (q == Qos::kReliable) {
    // Keep all, up to kReliableDepth samples: a subscriber that lags holds
    // the publisher back (a write waits up to 10 s) instead of either side
    // queueing without bound.
    dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
    dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
    dds_qset_resource_limits(qos, kReliableDepth, DDS_LENGTH_UNLIMITED, DDS_LENGTH_UNLIMITED);
  } else {
    dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
    dds_qset_history(qos, DDS_HISTORY_KEEP_LAST, 5);
  }
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  return qos;
}

struct QosHolder {
  explicit QosHolder(Qos q) : qos(make_qos(q)) {}
  ~QosHolder() { dds_delete_qos(qos); }
  QosHolder(const QosHolder&) = delete;
  QosHolder& operator=(const QosHolder&) = delete;
  dds_qos_t* qos;
};

dds_entity_t make_topic(dds_entity_t participant, const dds_topic_descriptor_t* desc, const std::string& ros_topic) {
  const std::string name = dds_topic(ros_topic);
  return check(dds_create_topic(participant, desc, name.c_str(), nullptr, nullptr), "cannot create topic " + name);
}

char* cstr(const std::string& s) { return const_cast<char*>(s.c_str()); }

std_msgs_msg_dds__Header_ header(double stamp, const std::string& frame_id) {
  std_msgs_msg_dds__Header_ h{};
  const Stamp s = to_stamp(stamp);
  h.stamp.sec = s.sec;
  h.stamp.nanosec = s.nanosec;
  h.frame_id = cstr(frame_id);
  return h;
}

template <class Seq, class T>
void view(Seq& seq, std::vector<T>& v) {
  seq._maximum = seq._length = static_cast<std::uint32_t>(v.size());
  seq._buffer = v.data();
  seq._release = false;
}

const std::string kEmpty;

}  // namespace

Qos parse_qos(const std::string& name) {
  if (name == "reliable") return Qos::kReliable;
  if (name == "sensor_data") return Qos::kSensorData;
  throw ConfigError("qos '" + name + "': valid are reliable (ROS 2's default profile) and sensor_data");
}

std::string dds_topic(const std::string& ros_topic) {
  std::string t = ros_topic;
  while (!t.empty() && t.front() == '/') t.erase(t.begin());
  return "rt/" + t;
}

Stamp to_stamp(double seconds) {
  Stamp s;
  if (!std::isfinite(seconds)) return s;
  double whole = std::floor(seconds);
  auto nanos = static_cast<std::int64_t>(std::llround((seconds - whole) * 1e9));
  if (nanos >= 1000000000) nanos -= 1000000000, whole += 1;
  s.sec = static_cast<std::int32_t>(whole);
  s.nanosec = static_cast<std::uint32_t>(nanos);
  return s;
}

double from_stamp(const Stamp& s) { return static_cast<double>(s.sec) + static_cast<double>(s.nanosec) * 1e-9; }

ImageData encode_depth(const DepthFrame& f) {
  ImageData img;
  img.width = static_cast<std::uint32_t>(f.camera.width);
  img.height = static_cast<std::uint32_t>(f.camera.height);
  img.encoding = "32FC1";
  img.bigendian = host_is_big_endian();
  img.step = img.width * 4;
  img.data.resize(f.depth.size() * 4);
  const bool has_flags = f.flags.size() == f.depth.size();
  for (std::size_t i = 0; i < f.depth.size(); ++i) {
    float z = f.depth[i];
    if (!(z > 0) || !std::isfinite(z) || (has_flags && f.flags[i] != kPixelValid)) z = kNaN;
    std::memcpy(&img.data[i * 4], &z, 4);
  }
  return img;
}

DepthFrame decode_depth(const ImageData& img, const CameraIntrinsics& camera) {
  const bool u16 = img.encoding == "16UC1" || img.encoding == "mono16";
  const bool f32 = img.encoding == "32FC1";
  if (!u16 && !f32)
    throw std::runtime_error("depth image encoding '" + img.encoding + "': expected 16UC1, mono16 or 32FC1");
  const std::size_t bytes = u16 ? 2 : 4;
  if (img.width == 0 || img.height == 0) throw std::runtime_error("depth image of size 0");
  if (img.step < img.width * bytes)
    throw std::runtime_error(fmt::format("depth image step {} is less than width {} x {} bytes", img.step,
                                         img.width, bytes));
  if (img.data.size() < static_cast<std::size_t>(img.step) * img.height)
    throw std::runtime_error(fmt::format("depth image data holds {} bytes, {} rows of {} need {}", img.data.size(),
                                         img.height, img.step, static_cast<std::size_t>(img.step) * img.height));
  DepthFrame f;
  f.camera = camera;
  f.camera.width = static_cast<int>(img.width);
  f.camera.height = static_cast<int>(img.height);
  f.depth.resize(static_cast<std::size_t>(img.width) * img.height);
  f.flags.assign(f.depth.size(), kPixelValid);
  const bool swap = img.bigendian != host_is_big_endian();
  for (std::uint32_t v = 0; v < img.height; ++v)
    for (std::uint32_t u = 0; u < img.width; ++u) {
      std::uint8_t b[4];
      std::memcpy(b, &img.data[static_cast<std::size_t>(v) * img.step + u * bytes], bytes);
      if (swap) std::reverse(b, b + bytes);
      float z = 0;
      if (u16) {
        std::uint16_t mm = 0;
        std::memcpy(&mm, b, 2);
        z = static_cast<float>(mm) * 0.001f;
      } else {
        std::memcpy(&z, b, 4);
      }
      const std::size_t i = static_cast<std::size_t>(v) * img.width + u;
      if (!(z > 0) || !std::isfinite(z)) {
        f.depth[i] = 0;
        f.flags[i] = kPixelNoReturn;
      } else {
        f.depth[i] = z;
      }
    }
  return f;
}

std::array<double, 9> camera_k(const CameraIntrinsics& c) { return {c.fx, 0, c.cx, 0, c.fy, c.cy, 0, 0, 1}; }

void apply_camera_k(const std::array<double, 9>& k, std::uint32_t width, std::uint32_t height,
                    CameraIntrinsics& c) {
  if (!(k[0] > 0) || !(k[4] > 0) || !std::isfinite(k[0]) || !std::isfinite(k[4]) || !std::isfinite(k[2]) ||
      !std::isfinite(k[5]))
    throw std::runtime_error(fmt::format("camera_info K [{}, {}, {}, {}, {}, {}, ...] is no pinhole camera "
                                         "(fx and fy must be positive)",
                                         k[0], k[1], k[2], k[3], k[4], k[5]));
  c.fx = k[0], c.fy = k[4], c.cx = k[2], c.cy = k[5];
  if (width > 0 && height > 0) c.width = static_cast<int>(width), c.height = static_cast<int>(height);
}

// ---------------------------------------------------------------- Writers

struct Writers::Impl {
  int domain = 0;
  Qos qos = Qos::kReliable;
  SinkTopics topics;
  std::string frame_id;
  dds_entity_t participant = 0;
  dds_entity_t w_depth = 0, w_info = 0, w_imu = 0, w_cloud = 0, w_result = 0, w_markers = 0;
  std::vector<dds_entity_t> all;

  dds_entity_t writer(dds_entity_t& w, const dds_topic_descriptor_t* desc, const std::string& topic) {
    if (w != 0) return w;
    if (participant == 0) participant = Participants::get(domain);
    QosHolder q(qos);
    const dds_entity_t t = make_topic(participant, desc, topic);
    w = check(dds_create_writer(participant, t, q.qos, nullptr), "cannot create a writer on " + dds_topic(topic));
    all.push_back(w);
    return w;
  }
  static void write(dds_entity_t w, const void* sample, const std::string& topic) {
    if (const dds_return_t rc = dds_write(w, sample); rc < 0) fail("cannot write on " + dds_topic(topic), rc);
  }
};

Writers::Writers(int domain, Qos qos, SinkTopics topics, std::string frame_id)
    : impl_(std::make_unique<Impl>()) {
  impl_->domain = domain;
  impl_->qos = qos;
  impl_->topics = std::move(topics);
  impl_->frame_id = std::move(frame_id);
}

Writers::~Writers() {
  for (dds_entity_t w : impl_->all) dds_delete(w);
}

void Writers::prepare(bool depth, bool imu, bool cloud, bool result) {
  Impl& m = *impl_;
  if (depth) {
    m.writer(m.w_depth, &sensor_msgs_msg_dds__Image__desc, m.topics.depth);
    m.writer(m.w_info, &sensor_msgs_msg_dds__CameraInfo__desc, m.topics.camera_info);
  }
  if (imu) m.writer(m.w_imu, &sensor_msgs_msg_dds__Imu__desc, m.topics.imu);
  if (cloud) m.writer(m.w_cloud, &sensor_msgs_msg_dds__PointCloud2__desc, m.topics.cloud);
  if (result) {
    m.writer(m.w_result, &graspflow_msgs_msg_dds__Result__desc, m.topics.result);
    m.writer(m.w_markers, &visualization_msgs_msg_dds__MarkerArray__desc, m.topics.markers);
  }
}

void Writers::depth(const DepthFrame& f, double stamp) {
  Impl& m = *impl_;
  prepare(true, false, false, false);
  // Camera info first: a subscriber pairs the image with the info it has.
  sensor_msgs_msg_dds__CameraInfo_ info{};
  info.header = header(stamp, m.frame_id);
  info.width = static_cast<std::uint32_t>(f.camera.width);
  info.height = static_cast<std::uint32_t>(f.camera.height);
  const std::string model = "plumb_bob";
  info.distortion_model = cstr(model);
  std::vector<double> d(5, 0.0);
  view(info.d, d);
  const auto k = camera_k(f.camera);
  std::copy(k.begin(), k.end(), info.k);
  const double r[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::copy(r, r + 9, info.r);
  const double p[12] = {f.camera.fx, 0, f.camera.cx, 0, 0, f.camera.fy, f.camera.cy, 0, 0, 0, 1, 0};
  std::copy(p, p + 12, info.p);
  Impl::write(m.w_info, &info, m.topics.camera_info);

  ImageData img = encode_depth(f);
  sensor_msgs_msg_dds__Image_ msg{};
  msg.header = header(stamp, m.frame_id);
  msg.width = img.width;
  msg.height = img.height;
  msg.encoding = cstr(img.encoding);
  msg.is_bigendian = img.bigendian ? 1 : 0;
  msg.step = img.step;
  view(msg.data, img.data);
  Impl::write(m.w_depth, &msg, m.topics.depth);
}

void Writers::imu(const ImuSample& s, double stamp) {
  Impl& m = *impl_;
  prepare(false, true, false, false);
  sensor_msgs_msg_dds__Imu_ msg{};
  msg.header = header(stamp, m.frame_id);
  msg.orientation.w = 1;
  msg.orientation_covariance[0] = -1;  // ROS: no orientation estimate
  msg.linear_acceleration.x = s.accel[0];
  msg.linear_acceleration.y = s.accel[1];
  msg.linear_acceleration.z = s.accel[2];
  if (s.has_gyro) {
    msg.angular_velocity.x = s.gyro[0];
    msg.angular_velocity.y = s.gyro[1];
    msg.angular_velocity.z = s.gyro[2];
  } else {
    msg.angular_velocity_covariance[0] = -1;  // ROS: no angular velocity
  }
  Impl::write(m.w_imu, &msg, m.topics.imu);
}

void Writers::cloud(const PointCloud& c, double stamp) {
  Impl& m = *impl_;
  prepare(false, false, true, false);
  const std::string x = "x", y = "y", z = "z";
  std::vector<sensor_msgs_msg_dds__PointField_> fields(3);
  const std::string* names[3] = {&x, &y, &z};
  for (std::uint32_t k = 0; k < 3; ++k) {
    fields[k].name = cstr(*names[k]);
    fields[k].offset = 4 * k;
    fields[k].datatype = 7;  // FLOAT32
    fields[k].count = 1;
  }
  std::vector<std::uint8_t> data(c.points.size() * 12);
  if (!c.points.empty()) std::memcpy(data.data(), c.points.data(), data.size());
  sensor_msgs_msg_dds__PointCloud2_ msg{};
  msg.header = header(stamp, m.frame_id);
  msg.height = static_cast<std::uint32_t>(std::max(c.height, 1));
  msg.width = static_cast<std::uint32_t>(c.height > 0 ? c.width : static_cast<int>(c.points.size()));
  view(msg.fields, fields);
  msg.is_bigendian = host_is_big_endian();
  msg.point_step = 12;
  msg.row_step = 12 * msg.width;
  view(msg.data, data);
  msg.is_dense = c.valid.size() == c.points.size();
  Impl::write(m.w_cloud, &msg, m.topics.cloud);
}

void Writers::result(const FrameRecord& record, const std::string& json, const Objects* objects, double stamp) {
  Impl& m = *impl_;
  prepare(false, false, false, true);
  graspflow_msgs_msg_dds__Result_ res{};
  res.header = header(stamp, m.frame_id);
  res.frame = record.frame;
  res.mode = cstr(record.mode);
  const std::string outcome = to_string(record.outcome);
  res.outcome = cstr(outcome);
  res.confidence = record.confidence;
  res.json = cstr(json);
  Impl::write(m.w_result, &res, m.topics.result);

  // Markers: DELETEALL, then per object its box and its grasp points.
  const std::size_t n = objects ? objects->objects.size() : 0;
  std::vector<visualization_msgs_msg_dds__Marker_> markers(1 + 2 * n);
  std::vector<std::vector<geometry_msgs_msg_dds__Point_>> points(n);
  const std::string ns_box = "graspflow/boxes", ns_grasp = "graspflow/grasp";
  for (auto& mk : markers) {
    mk.header = header(stamp, m.frame_id);
    mk.ns = cstr(kEmpty);
    mk.texture_resource = mk.text = mk.mesh_resource = cstr(kEmpty);
    mk.texture.header = header(stamp, m.frame_id);
    mk.texture.format = cstr(kEmpty);
    mk.mesh_file.filename = cstr(kEmpty);
    mk.pose.orientation.w = 1;
  }
  markers[0].action = 3;  // DELETEALL
  for (std::size_t i = 0; i < n; ++i) {
    const DetectedObject& o = objects->objects[i];
    const int id = o.track >= 0 ? o.track : static_cast<int>(i);
    auto& box = markers[1 + 2 * i];
    box.ns = cstr(ns_box);
    box.id = id;
    box.type = 1;    // CUBE
    box.action = 0;  // ADD
    box.pose.position = {o.centroid[0], o.centroid[1], o.centroid[2]};
    Eigen::Matrix3d axes;
    for (int k = 0; k < 3; ++k) axes.col(k) = Eigen::Vector3d(o.axes[k][0], o.axes[k][1], o.axes[k][2]);
    if (axes.determinant() < 0) axes.col(2) = -axes.col(2);
    const Eigen::Quaterniond q(axes);
    box.pose.orientation = {q.x(), q.y(), q.z(), q.w()};
    box.scale = {std::max(o.extent[0], 1e-3), std::max(o.extent[1], 1e-3), std::max(o.extent[2], 1e-3)};
    box.color = {0.2f, 0.4f, 1.0f, 0.5f};
    auto& grasp = markers[2 + 2 * i];
    grasp.ns = cstr(ns_grasp);
    grasp.id = id;
    grasp.type = 7;  // SPHERE_LIST
    grasp.action = 0;
    grasp.scale = {0.01, 0.01, 0.01};
    grasp.color = {1.0f, 0.3f, 0.7f, 1.0f};
    for (const Vec3& g : o.grasp) points[i].push_back({g[0], g[1], g[2]});
    view(grasp.points, points[i]);
  }
  visualization_msgs_msg_dds__MarkerArray_ array{};
  view(array.markers, markers);
  Impl::write(m.w_markers, &array, m.topics.markers);
}

int Writers::matched() const {
  if (impl_->all.empty()) return -1;
  int least = std::numeric_limits<int>::max();
  for (dds_entity_t w : impl_->all) {
    dds_publication_matched_status_t st{};
    if (dds_get_publication_matched_status(w, &st) < 0) return 0;
    least = std::min(least, static_cast<int>(st.current_count));
  }
  return least;
}

void Writers::wait_for_acks(double timeout_s) {
  if (impl_->qos != Qos::kReliable) return;
  for (dds_entity_t w : impl_->all) dds_wait_for_acks(w, static_cast<dds_duration_t>(timeout_s * 1e9));
}

// ----------------------------------------------------------- CameraReader

struct CameraReader::Impl {
  Options o;
  dds_entity_t participant = 0, r_depth = 0, r_info = 0, r_imu = 0, waitset = 0;
  std::vector<dds_entity_t> owned;
  std::optional<CameraIntrinsics> intrinsics;  ///< from the last CameraInfo
  std::deque<ImuSample> imu;                   ///< received, oldest first
  bool seen_publisher = false;

  dds_entity_t reader(const dds_topic_descriptor_t* desc, const std::string& topic, Qos qos) {
    QosHolder q(qos);
    const dds_entity_t t = make_topic(participant, desc, topic);
    const dds_entity_t r =
        check(dds_create_reader(participant, t, q.qos, nullptr), "cannot create a reader on " + dds_topic(topic));
    owned.push_back(r);
    return r;
  }

  // Takes every pending CameraInfo (the last one counts) and IMU sample.
  void drain() {
    void* samples[16] = {};
    dds_sample_info_t infos[16];
    for (;;) {
      const dds_return_t n = dds_take(r_info, samples, infos, 16, 16);
      if (n <= 0) break;
      for (dds_return_t i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        const auto* m = static_cast<const sensor_msgs_msg_dds__CameraInfo_*>(samples[i]);
        CameraIntrinsics c = intrinsics.value_or(o.camera);
        std::array<double, 9> k{};
        std::copy(m->k, m->k + 9, k.begin());
        try {
          apply_camera_k(k, m->width, m->height, c);
          intrinsics = c;
        } catch (const std::exception&) {
          // A bad CameraInfo is not used; the image it comes with fails below if there is none.
        }
      }
      dds_return_loan(r_info, samples, n);
    }
    if (r_imu == 0) return;
    for (;;) {
      const dds_return_t n = dds_take(r_imu, samples, infos, 16, 16);
      if (n <= 0) break;
      for (dds_return_t i = 0; i < n; ++i) {
        if (!infos[i].valid_data) continue;
        const auto* m = static_cast<const sensor_msgs_msg_dds__Imu_*>(samples[i]);
        ImuSample s;
        s.stamp = from_stamp({m->header.stamp.sec, m->header.stamp.nanosec});
        s.accel = {m->linear_acceleration.x, m->linear_acceleration.y, m->linear_acceleration.z};
        s.has_gyro = !(m->angular_velocity_covariance[0] < 0);
        if (s.has_gyro) s.gyro = {m->angular_velocity.x, m->angular_velocity.y, m->angular_velocity.z};
        s.imu_to_camera = o.imu_to_camera;
        if (std::isfinite(s.accel[0]) && std::isfinite(s.accel[1]) && std::isfinite(s.accel[2])) imu.push_back(s);
      }
      dds_return_loan(r_imu, samples, n);
    }
    while (imu.size() > 4096) imu.pop_front();
  }

  // The IMU sample nearest `stamp` within max_imu_gap; samples older than it are dropped.
  std::optional<ImuSample> imu_for(double stamp) {
    std::optional<ImuSample> best;
    double gap = o.max_imu_gap;
    for (const ImuSample& s : imu)
      if (std::abs(s.stamp - stamp) <= gap) gap = std::abs(s.stamp - stamp), best = s;
    while (!imu.empty() && imu.front().stamp < stamp - o.max_imu_gap) imu.pop_front();
    return best;
  }

  bool has_imu_at_or_after(double stamp) const {
    return std::any_of(imu.begin(), imu.end(), [&](const ImuSample& s) { return s.stamp >= stamp - 1e-9; });
  }

  int publishers() const {
    dds_subscription_matched_status_t st{};
    if (dds_get_subscription_matched_status(r_depth, &st) < 0) return 0;
    return static_cast<int>(st.current_count);
  }
};

CameraReader::CameraReader(Options o) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.o = std::move(o);
  m.participant = Participants::get(m.o.domain);
  m.r_depth = m.reader(&sensor_msgs_msg_dds__Image__desc, m.o.depth_topic, m.o.qos);
  // Camera info and IMU: reliable whatever the images' profile (drivers publish them so).
  m.r_info = m.reader(&sensor_msgs_msg_dds__CameraInfo__desc, m.o.info_topic, m.o.qos);
  if (!m.o.imu_topic.empty()) m.r_imu = m.reader(&sensor_msgs_msg_dds__Imu__desc, m.o.imu_topic, m.o.qos);
  m.waitset = check(dds_create_waitset(m.participant), "cannot create a waitset");
  m.owned.push_back(m.waitset);
  const dds_entity_t cond = check(dds_create_readcondition(m.r_depth, DDS_ANY_STATE), "cannot create a read condition");
  if (const dds_return_t rc = dds_waitset_attach(m.waitset, cond, m.r_depth); rc < 0) fail("cannot attach", rc);
  if (const dds_return_t rc = dds_set_status_mask(m.r_depth, DDS_SUBSCRIPTION_MATCHED_STATUS); rc < 0)
    fail("cannot watch the publishers", rc);
  if (const dds_return_t rc = dds_waitset_attach(m.waitset, m.r_depth, m.r_depth); rc < 0) fail("cannot attach", rc);
}

CameraReader::~CameraReader() {
  for (auto it = impl_->owned.rbegin(); it != impl_->owned.rend(); ++it) dds_delete(*it);
}

std::optional<ReceivedFrame> CameraReader::next(double timeout_s) {
  Impl& m = *impl_;
  const auto start = std::chrono::steady_clock::now();
  for (;;) {
    void* sample[1] = {nullptr};
    dds_sample_info_t info[1];
    const dds_return_t n = dds_take(m.r_depth, sample, info, 1, 1);
    if (n > 0) {
      if (!info[0].valid_data) {
        dds_return_loan(m.r_depth, sample, n);
        continue;
      }
      const auto* msg = static_cast<const sensor_msgs_msg_dds__Image_*>(sample[0]);
      ImageData img;
      img.width = msg->width;
      img.height = msg->height;
      img.step = msg->step;
      img.encoding = msg->encoding ? msg->encoding : "";
      img.bigendian = msg->is_bigendian != 0;
      img.data.assign(msg->data._buffer, msg->data._buffer + msg->data._length);
      const double stamp = from_stamp({msg->header.stamp.sec, msg->header.stamp.nanosec});
      dds_return_loan(m.r_depth, sample, n);
      m.seen_publisher = true;
      // Its CameraInfo and IMU sample may still be on their way (other topics).
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(m.o.pair_wait);
      for (;;) {
        m.drain();
        const bool info_ok = m.intrinsics.has_value();
        const bool imu_ok = m.r_imu == 0 || m.has_imu_at_or_after(stamp);
        if ((info_ok && imu_ok) || std::chrono::steady_clock::now() >= deadline) break;
        std::this_thread::sleep_for(std::chrono::microseconds(200));
      }
      if (!m.intrinsics)
        throw std::runtime_error("depth image at " + fmt::format("{:.6f}", stamp) + " s without a camera_info on " +
                                 dds_topic(m.o.info_topic));
      ReceivedFrame f;
      f.depth = decode_depth(img, *m.intrinsics);
      f.depth.origin = dds_topic(m.o.depth_topic);
      f.stamp = stamp;
      if (m.r_imu != 0) f.imu = m.imu_for(stamp);
      return f;
    }
    if (n < 0) fail("cannot take from " + dds_topic(m.o.depth_topic), n);
    const int pubs = m.publishers();
    if (pubs > 0) m.seen_publisher = true;
    if (m.seen_publisher && pubs == 0) {
      // The publishers left: anything they wrote before leaving is taken first.
      const dds_return_t left = dds_read(m.r_depth, sample, info, 1, 1);
      if (left <= 0) return std::nullopt;
      dds_return_loan(m.r_depth, sample, left);
      continue;
    }
    if (timeout_s > 0 && std::chrono::steady_clock::now() - start >= std::chrono::duration<double>(timeout_s)) {
      timed_out_ = true;
      return std::nullopt;
    }
    dds_waitset_wait(m.waitset, nullptr, 0, DDS_MSECS(50));
  }
}

}  // namespace graspflow::dds
