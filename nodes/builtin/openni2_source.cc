#include "builtin/openni2_source.h"

#include <OpenNI.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <mutex>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "graspflow/registry.h"
#include "io/camera_model.h"
#include "io/data_path.h"

namespace graspflow::sources {

namespace fs = std::filesystem;

namespace {

constexpr const char* kScheme = "openni2:";
constexpr const char* kWhatToCheck =
    "check that the camera is plugged in (USB 2 or 3, its own power where it needs one), that this "
    "user may open it (the udev rules of libopenni2-0, /lib/udev/rules.d/60-libopenni2-0.rules), "
    "that OpenNI2 has a driver for it (/usr/lib/<arch>/OpenNI2/Drivers: PS1080 for PrimeSense and "
    "Xtion, PSLink; Orbbec's own for Astra) and that no other program holds it";

// OpenNI2 is one context per process: initialized at the first use and
// kept for the process's life. OpenNI2::shutdown() unloads its drivers,
// which leave the memory of their device lists and threads behind (reported
// as leaks from unloaded modules, which no suppression can name); a device
// and its streams are closed when the source goes, the library stays.
std::mutex g_openni_mutex;
bool g_openni_ready = false;

void openni_acquire() {
  std::lock_guard<std::mutex> lock(g_openni_mutex);
  if (g_openni_ready) return;
  if (openni::OpenNI::initialize() != openni::STATUS_OK)
    throw SourceGone(fmt::format("openni2_source: OpenNI2 cannot start: {}",
                                 openni::OpenNI::getExtendedError()));
  g_openni_ready = true;
}

bool is_oni(const std::string& path) { return fs::path(path).extension() == ".oni"; }

// "" and "openni2:" = any device; "openni2:URI" = that device.
std::string device_uri(const std::string& path) {
  return path.rfind(kScheme, 0) == 0 ? path.substr(std::string(kScheme).size()) : path;
}

}  // namespace

// The open OpenNI2 device and its depth stream.
struct Openni2Session {
  openni::Device device;
  openni::VideoStream depth;
  ~Openni2Session() {
    depth.stop();
    depth.destroy();
    device.close();
  }
};

void Openni2SourceNode::Params::visit(ParamVisitor& v) {
  v.field("path", path,
          "'' = the first connected device; a device URI (openni2:URI, or as `graspflow devices` lists "
          "it); or an OpenNI2 recording (.oni)");
  v.field("camera", camera,
          "camera file for the intrinsics, range and noise model ('' = a camera.yaml beside the .oni, "
          "else the stream's fields of view and min_range / max_range)");
  v.field("min_range", min_range, "nearest valid depth (m) without a camera file", Limits::range(0, 100));
  v.field("max_range", max_range, "farthest valid depth (m) without a camera file", Limits::range(0, 100));
  v.field("accelerometer", accelerometer,
          "accelerometer samples in the TUM layout ('timestamp ax ay az', stamps in the device clock's "
          "seconds; '' = accelerometer.txt beside the .oni, if there)");
  v.field("accel", accel,
          "a fixed accelerometer reading [ax, ay, az] (m/s^2; at rest it points up) for a camera held "
          "still; [] = none");
  v.field("imu_to_camera", imu_to_camera,
          "rotates the accelerometer's axes into the depth camera's (row-major 3x3; [] = camera.yaml's, "
          "else the identity)",
          Limits::range(-1, 1));
  v.field("max_imu_gap", max_imu_gap, "accelerometer samples farther than this (s) from a frame are not its",
          Limits::range(0, 10));
  v.field("timeout_s", timeout_s, "no depth frame for this long (s): the device is gone",
          Limits::range(0.01, 3600.0));
  v.field("realtime", realtime, "play a recording at its recorded rate (default: every frame, in order)");
}

NodeSpec Openni2SourceNode::spec() {
  return NodeSpec("openni2_source",
                  "An OpenNI2 depth camera (PrimeSense, Xtion, Astra) or an OpenNI2 recording (.oni); "
                  "reader for `--input FILE.oni`. Gravity from an accelerometer file in the TUM layout "
                  "or a fixed reading (OpenNI2 carries no IMU).")
      .concurrency(Concurrency::kSerial)
      .state("the open device or recording and its read position")
      .example(R"(- id: source
  type: openni2_source
  params: {path: "", camera: configs/cameras/kinect_v1.yaml})");
}

bool Openni2SourceNode::accepts_input(const std::string& path) {
  if (path.rfind(kScheme, 0) == 0) return true;
  std::error_code ec;
  return is_oni(path) && fs::is_regular_file(path, ec);
}

Openni2SourceNode::Openni2SourceNode(const Params& p) : params_(p) {
  if (!p.imu_to_camera.empty())
    if (const std::string why = imu_to_camera_problem(p.imu_to_camera); !why.empty())
      throw ConfigError("openni2_source: imu_to_camera: " + why);
  if (!p.accel.empty()) {
    if (p.accel.size() != 3)
      throw ConfigError(fmt::format("openni2_source: accel has {} values; give [ax, ay, az]", p.accel.size()));
    const Vec3 a{p.accel[0], p.accel[1], p.accel[2]};
    const double g = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    if (!(g > 1.0 && g < 30.0))
      throw ConfigError(fmt::format("openni2_source: accel [{}, {}, {}] has magnitude {:.3g} m/s^2; a reading "
                                    "at rest is about 9.8",
                                    a[0], a[1], a[2], g));
    fixed_accel_ = a;
  }
  if (!p.accelerometer.empty() && fixed_accel_)
    throw ConfigError("openni2_source: give accelerometer (a file) or accel (a fixed reading), not both");
  std::error_code ec;
  recording_ = is_oni(p.path);
  std::string yaml;
  if (recording_) {
    file_ = resolve_data_path(p.path);
    if (!fs::is_regular_file(file_, ec)) throw ConfigError(p.path + ": no such .oni file");
    const fs::path folder = fs::path(file_).parent_path();
    if (p.camera.empty() && fs::exists(folder / "camera.yaml", ec)) yaml = (folder / "camera.yaml").string();
    if (p.accelerometer.empty() && !fixed_accel_ && fs::exists(folder / "accelerometer.txt", ec))
      accel_.accel = read_tum_accel((folder / "accelerometer.txt").string());
    if (fs::exists(folder / "groundtruth.jsonl", ec)) truth_ = read_truth_lines((folder / "groundtruth.jsonl").string());
  }
  camera_.min_range = p.min_range;
  camera_.max_range = p.max_range;
  if (!yaml.empty()) {
    const SequenceCameraFile f = read_sequence_camera(yaml, camera_, 1000.0);
    given_camera_ = f.camera;
    if (f.imu_to_camera) imu_to_camera_ = *f.imu_to_camera;
  } else if (!p.camera.empty()) {
    const std::string path = resolve_data_path(p.camera);
    require_data_file(p.camera, path, "camera");
    given_camera_ = load_camera(path).intrinsics;
  }
  if (given_camera_) camera_ = *given_camera_;
  if (!(camera_.max_range > camera_.min_range))
    throw ConfigError(fmt::format("openni2_source: max_range {} must exceed min_range {}", camera_.max_range,
                                  camera_.min_range));
  if (!p.accelerometer.empty()) {
    const std::string path = resolve_data_path(p.accelerometer);
    require_data_file(p.accelerometer, path, "accelerometer");
    accel_.accel = read_tum_accel(path);
  }
  if (!p.imu_to_camera.empty()) std::copy(p.imu_to_camera.begin(), p.imu_to_camera.end(), imu_to_camera_.begin());
  accel_.imu_to_camera = imu_to_camera_;
  if (accel_.accel.empty() && !fixed_accel_)
    spdlog::warn("openni2_source: no accelerometer file and no fixed `accel` reading: frames from {} carry no "
                 "gravity, so no plane can be called horizontal or vertical",
                 recording_ ? file_ : std::string("the device"));
}

Openni2SourceNode::~Openni2SourceNode() = default;

std::string Openni2SourceNode::device_name() const {
  if (recording_) return "the recording " + file_;
  const std::string uri = device_uri(params_.path);
  return uri.empty() ? "the first OpenNI2 device" : "the OpenNI2 device " + uri;
}

void Openni2SourceNode::open() {
  openni_acquire();
  auto s = std::make_unique<Openni2Session>();
  const std::string uri = recording_ ? file_ : device_uri(params_.path);
  if (!recording_) {
    openni::Array<openni::DeviceInfo> list;
    openni::OpenNI::enumerateDevices(&list);
    if (list.getSize() == 0)
      throw SourceGone(fmt::format("openni2_source: no OpenNI2 device connected: {}", kWhatToCheck));
  }
  if (s->device.open(uri.empty() ? openni::ANY_DEVICE : uri.c_str()) != openni::STATUS_OK)
    throw SourceGone(fmt::format("openni2_source: cannot open {}: {}{}", device_name(),
                                 openni::OpenNI::getExtendedError(), recording_ ? "" : kWhatToCheck));
  if (!s->device.hasSensor(openni::SENSOR_DEPTH))
    throw SourceGone(fmt::format("openni2_source: {} has no depth stream", device_name()));
  if (s->depth.create(s->device, openni::SENSOR_DEPTH) != openni::STATUS_OK)
    throw SourceGone(fmt::format("openni2_source: {}: cannot create its depth stream: {}", device_name(),
                                 openni::OpenNI::getExtendedError()));
  if (recording_) {
    openni::PlaybackControl* playback = s->device.getPlaybackControl();
    if (playback == nullptr) throw SourceGone(fmt::format("openni2_source: {} is not a recording", file_));
    playback->setRepeatEnabled(false);
    // Manual (-1): the player makes the next frame when the reader asks for
    // one (waitForAnyStream pokes it), so every frame arrives, in order.
    playback->setSpeed(params_.realtime ? 1.0f : -1.0f);
    frames_total_ = playback->getNumberOfFrames(s->depth);
    if (frames_total_ <= 0) throw SourceGone(fmt::format("openni2_source: {} holds no depth frames", file_));
    if (!truth_.empty() && truth_.size() != static_cast<std::size_t>(frames_total_))
      throw SourceGone(fmt::format("openni2_source: groundtruth.jsonl beside {} has {} lines for its {} depth frames",
                                   file_, truth_.size(), frames_total_));
  } else {
    s->depth.setMirroringEnabled(false);
  }
  if (s->depth.start() != openni::STATUS_OK)
    throw SourceGone(fmt::format("openni2_source: {} does not start its depth stream: {}{}", device_name(),
                                 openni::OpenNI::getExtendedError(), recording_ ? "" : kWhatToCheck));
  const openni::VideoMode mode = s->depth.getVideoMode();
  const int w = mode.getResolutionX(), h = mode.getResolutionY();
  if (w <= 0 || h <= 0) throw SourceGone(fmt::format("openni2_source: {}: depth stream of {}x{}", device_name(), w, h));
  if (given_camera_) {
    if (given_camera_->width != w || given_camera_->height != h)
      throw SourceGone(fmt::format("openni2_source: {} streams {}x{} depth, the camera file says {}x{}", device_name(),
                                   w, h, given_camera_->width, given_camera_->height));
  } else {
    const double hfov = s->depth.getHorizontalFieldOfView(), vfov = s->depth.getVerticalFieldOfView();
    if (!(hfov > 0.1 && hfov < 3.0 && vfov > 0.1 && vfov < 3.0))
      throw SourceGone(fmt::format("openni2_source: {} gives fields of view {} x {} rad; give a camera file "
                                   "(`camera`)",
                                   device_name(), hfov, vfov));
    camera_.width = w;
    camera_.height = h;
    camera_.fx = w / 2.0 / std::tan(hfov / 2);
    camera_.fy = h / 2.0 / std::tan(vfov / 2);
    camera_.cx = (w - 1) / 2.0;
    camera_.cy = (h - 1) / 2.0;
  }
  spdlog::info("openni2_source: streaming {}x{} depth from {}{}", w, h, device_name(),
               recording_ ? fmt::format(" ({} frames)", frames_total_) : std::string());
  session_ = std::move(s);
}

bool Openni2SourceNode::pull(Context& ctx) {
  if (!session_) open();
  if (recording_ && frames_read_ >= frames_total_) {
    if (imu_gaps_ > 0)
      spdlog::warn("{}: {} frames had no accelerometer sample within {} s", file_, imu_gaps_, params_.max_imu_gap);
    return false;
  }
  openni::VideoStream* streams[] = {&session_->depth};
  int ready = -1;
  const int timeout_ms = static_cast<int>(params_.timeout_s * 1000);
  if (openni::OpenNI::waitForAnyStream(streams, 1, &ready, timeout_ms) != openni::STATUS_OK) {
    if (recording_)
      throw SourceGone(fmt::format("openni2_source: {} stopped after {} of its {} frames (no frame for {} s)", file_,
                                   frames_read_, frames_total_, params_.timeout_s));
    throw SourceGone(fmt::format("openni2_source: no depth frame from {} for {} s: {}", device_name(),
                                 params_.timeout_s, kWhatToCheck));
  }
  openni::VideoFrameRef ref;
  if (session_->depth.readFrame(&ref) != openni::STATUS_OK || !ref.isValid())
    throw SourceGone(fmt::format("openni2_source: {}: cannot read a depth frame: {}", device_name(),
                                 openni::OpenNI::getExtendedError()));
  const std::uint64_t index = static_cast<std::uint64_t>(frames_read_++);
  const double stamp = static_cast<double>(ref.getTimestamp()) * 1e-6;
  ctx.set_stamp(stamp);
  if (index < truth_.size()) ctx.put(kPorts.truth, truth_[index]);
  if (fixed_accel_) {
    ImuSample s;
    s.stamp = stamp;
    s.accel = *fixed_accel_;
    s.imu_to_camera = imu_to_camera_;
    ctx.put(kPorts.imu, s);
  } else if (!accel_.accel.empty()) {
    if (auto s = tum_imu_at(accel_, stamp, params_.max_imu_gap))
      ctx.put(kPorts.imu, *s);
    else
      ++imu_gaps_;
  }
  // The depth straight out of OpenNI2's buffer, row by row (its stride).
  const int w = ref.getWidth(), h = ref.getHeight(), stride = ref.getStrideInBytes();
  if (w <= 0 || h <= 0 || stride < w * 2 || ref.getDataSize() < stride * (h - 1) + w * 2)
    throw NodeError(fmt::format("{}: depth frame {}: it holds {} bytes, stride {}, for {}x{}", device_name(), index,
                                ref.getDataSize(), stride, w, h));
  const openni::PixelFormat format = ref.getVideoMode().getPixelFormat();
  double units_per_m = 0;
  if (format == openni::PIXEL_FORMAT_DEPTH_1_MM) units_per_m = 1000.0;
  if (format == openni::PIXEL_FORMAT_DEPTH_100_UM) units_per_m = 10000.0;
  if (units_per_m == 0)
    throw NodeError(fmt::format("{}: depth frame {} has pixel format {}, not DEPTH_1_MM or DEPTH_100_UM",
                                device_name(), index, static_cast<int>(format)));
  if (w != camera_.width || h != camera_.height)
    throw NodeError(fmt::format("{}: depth frame {} is {}x{} but the camera is {}x{}", device_name(), index, w, h,
                                camera_.width, camera_.height));
  DepthFrame out;
  out.camera = camera_;
  out.origin = recording_ ? fmt::format("{}#{}", file_, index) : device_name();
  const std::size_t n = static_cast<std::size_t>(w) * h;
  out.depth.resize(n);
  out.flags.resize(n);
  const float inv = static_cast<float>(1.0 / units_per_m);
  const auto* bytes = static_cast<const std::uint8_t*>(ref.getData());
  for (int v = 0; v < h; ++v) {
    const std::uint8_t* row = bytes + static_cast<std::size_t>(v) * stride;
    for (int u = 0; u < w; ++u) {
      openni::DepthPixel z;  // copied out: a row need not be 2-byte aligned
      std::memcpy(&z, row + 2 * u, sizeof z);
      const std::size_t k = static_cast<std::size_t>(v) * w + u;
      out.depth[k] = static_cast<float>(z) * inv;
      out.flags[k] = z == 0 ? kPixelNoReturn : kPixelValid;
    }
  }
  ctx.put(kPorts.depth, std::move(out));
  return true;
}
GRASPFLOW_REGISTER_NODE(Openni2SourceNode);

std::vector<std::string> openni2_devices() {
  openni_acquire();
  openni::Array<openni::DeviceInfo> list;
  openni::OpenNI::enumerateDevices(&list);
  std::vector<std::string> out;
  for (int i = 0; i < list.getSize(); ++i)
    out.push_back(fmt::format("openni2_source path openni2:{}: {} {} (OpenNI2)", list[i].getUri(),
                              list[i].getVendor(), list[i].getName()));
  return out;
}

}  // namespace graspflow::sources
