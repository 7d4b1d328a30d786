#include "builtin/freenect_source.h"

#include <libfreenect.h>
#include <sys/time.h>

#include <chrono>
#include <cstdlib>
#include <cstring>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "graspflow/registry.h"
#include "io/camera_model.h"
#include "io/data_path.h"
#include "io/fakenect_dump.h"

namespace graspflow::sources {

static_assert(sizeof(freenect_raw_tilt_state) == 12,
              "io/fakenect_dump.cc writes a 12-byte freenect_raw_tilt_state");

namespace {

constexpr const char* kWhatToCheck =
    "check that the camera is plugged in and powered (a Kinect v1 needs its own power supply), "
    "that this user may open it (the udev rule of libfreenect0.5, group plugdev), and that no "
    "other program holds it";

void depth_callback(freenect_device* dev, void* depth, std::uint32_t timestamp) {
  static_cast<FreenectSourceNode*>(freenect_get_user(dev))->on_depth(depth, timestamp);
}

}  // namespace

void FreenectSourceNode::Params::visit(ParamVisitor& v) {
  v.field("device", device, "device index among the connected cameras", Limits::range(0, 64));
  v.field("serial", serial, "open the camera with this serial instead ('' = by index)");
  v.field("camera", camera,
          "camera file: intrinsics, range, noise model (configs/cameras/kinect_v1.yaml)");
  v.field("imu_to_camera", imu_to_camera,
          "rotates the accelerometer's axes into the depth camera's frame (row-major 3x3; the "
          "Kinect's: diag(-1, -1, 1))");
  v.field("clock_hz", clock_hz, "ticks per second of the device's frame timestamps",
          Limits::range(1.0, 1e12));
  v.field("timeout_s", timeout_s, "no depth frame for this long (s): the device is gone",
          Limits::range(0.01, 3600.0));
  v.field("accelerometer", accelerometer, "read the built-in accelerometer (gravity)");
}

NodeSpec FreenectSourceNode::spec() {
  return NodeSpec("freenect_source",
                  "A live Kinect v1 through libfreenect: depth (11-bit codes made metric) and the "
                  "built-in accelerometer, stamped by the device's clock. FAKENECT_PATH and "
                  "libfreenect's fakenect library replay a dump (`graspflow record --format "
                  "fakenect`) through the same code.")
      .concurrency(Concurrency::kSerial)
      .state("the open device and its clock")
      .example(R"(- id: source
  type: freenect_source
  params: {device: 0})");
}

FreenectSourceNode::FreenectSourceNode(const Params& p) : params_(p) {
  const std::string problem = imu_to_camera_problem(p.imu_to_camera);
  if (!problem.empty()) throw ConfigError("freenect_source imu_to_camera: " + problem);
  const std::string path = resolve_data_path(p.camera);
  require_data_file(p.camera, path, "camera");
  camera_ = load_camera(path).intrinsics;
  if (camera_.width != kKinectWidth || camera_.height != kKinectHeight)
    throw ConfigError(fmt::format("freenect_source camera {}: {}x{}, but libfreenect's depth is {}x{}",
                                  p.camera, camera_.width, camera_.height, kKinectWidth, kKinectHeight));
  std::copy(p.imu_to_camera.begin(), p.imu_to_camera.end(), imu_to_camera_.begin());
}

FreenectSourceNode::~FreenectSourceNode() { close(); }

std::string FreenectSourceNode::device_name() const {
  if (replay_) return fmt::format("the fakenect dump {}", std::getenv("FAKENECT_PATH"));
  return params_.serial.empty() ? fmt::format("Kinect #{}", params_.device)
                                : fmt::format("Kinect with serial {}", params_.serial);
}

void FreenectSourceNode::open() {
  const char* dump = std::getenv("FAKENECT_PATH");
  replay_ = dump != nullptr;
  if (replay_) {
    // fakenect exits the process on a dump it cannot read: check it first.
    const std::string problem = fakenect_dump_problem(dump);
    if (!problem.empty()) throw SourceGone("freenect_source: FAKENECT_PATH: " + problem);
  }
  if (freenect_init(&ctx_, nullptr) < 0) {
    ctx_ = nullptr;
    throw SourceGone(fmt::format("freenect_source: libfreenect cannot start (USB unavailable): {}",
                                 kWhatToCheck));
  }
  freenect_set_log_level(ctx_, FREENECT_LOG_ERROR);
  freenect_select_subdevices(ctx_, static_cast<freenect_device_flags>(
                                       FREENECT_DEVICE_CAMERA |
                                       (params_.accelerometer ? FREENECT_DEVICE_MOTOR : 0)));
  const int n = freenect_num_devices(ctx_);
  if (n <= 0) throw SourceGone(fmt::format("freenect_source: no Kinect connected: {}", kWhatToCheck));
  const int opened = params_.serial.empty()
                         ? (params_.device < n ? freenect_open_device(ctx_, &dev_, static_cast<int>(params_.device)) : -1)
                         : freenect_open_device_by_camera_serial(ctx_, &dev_, params_.serial.c_str());
  if (opened < 0) {
    dev_ = nullptr;
    throw SourceGone(fmt::format("freenect_source: cannot open {} ({} connected): {}", device_name(), n,
                                 kWhatToCheck));
  }
  freenect_set_user(dev_, this);
  freenect_set_depth_callback(dev_, depth_callback);
  if (freenect_set_depth_mode(dev_, freenect_find_depth_mode(FREENECT_RESOLUTION_MEDIUM,
                                                             FREENECT_DEPTH_11BIT)) < 0 ||
      freenect_start_depth(dev_) < 0)
    throw SourceGone(fmt::format("freenect_source: {} does not start its depth stream: {}", device_name(),
                                 kWhatToCheck));
  spdlog::info("freenect_source: streaming from {}", device_name());
}

void FreenectSourceNode::close() {
  if (dev_) {
    freenect_stop_depth(dev_);
    freenect_close_device(dev_);
    dev_ = nullptr;
  }
  if (ctx_) {
    freenect_shutdown(ctx_);
    ctx_ = nullptr;
  }
}

void FreenectSourceNode::on_depth(const void* data, std::uint32_t timestamp) {
  const std::size_t n = std::size_t{kKinectWidth} * kKinectHeight;
  raw_.resize(n);
  std::memcpy(raw_.data(), data, n * sizeof(std::uint16_t));
  timestamp_ = timestamp;
  have_frame_ = true;
}

bool FreenectSourceNode::pull(Context& ctx) {
  if (!ctx_) open();
  have_frame_ = false;
  const auto start = std::chrono::steady_clock::now();
  while (!have_frame_) {
    timeval tv{0, 100000};
    if (freenect_process_events_timeout(ctx_, &tv) < 0) {
      if (replay_) return false;  // the end of the dump
      throw SourceGone(fmt::format("freenect_source: {} stopped (USB error): {}", device_name(), kWhatToCheck));
    }
    const double waited = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!have_frame_ && waited > params_.timeout_s)
      throw SourceGone(fmt::format("freenect_source: no depth frame from {} for {} s: {}", device_name(),
                                   params_.timeout_s, kWhatToCheck));
  }
  // The device clock, unwrapped (32 bits wrap after ~72 s at 60 MHz).
  if (last_ticks_) ticks_ += static_cast<std::uint32_t>(timestamp_ - *last_ticks_);
  last_ticks_ = timestamp_;
  const double stamp = static_cast<double>(ticks_) / params_.clock_hz;
  ctx.set_stamp(stamp);

  DepthFrame f;
  f.camera = camera_;
  f.origin = device_name();
  f.depth.resize(raw_.size());
  for (std::size_t i = 0; i < raw_.size(); ++i) {
    const double z = depth_from_raw(raw_[i]);
    f.depth[i] = z >= camera_.min_range && z <= camera_.max_range ? static_cast<float>(z) : 0.0f;
  }
  ctx.put(kPorts.depth, std::move(f));

  if (params_.accelerometer) {
    freenect_update_tilt_state(dev_);
    freenect_raw_tilt_state* state = freenect_get_tilt_state(dev_);
    double ax = 0, ay = 0, az = 0;
    if (state) freenect_get_mks_accel(state, &ax, &ay, &az);
    if (ax == 0 && ay == 0 && az == 0) {
      // No reading (no motor subdevice, or a dump without accelerometer lines).
      if (!warned_no_accel_)
        spdlog::warn("freenect_source: {} gives no accelerometer reading: frames carry no gravity",
                     device_name());
      warned_no_accel_ = true;
    } else {
      ImuSample imu;
      imu.stamp = stamp;
      imu.accel = {ax, ay, az};
      imu.imu_to_camera = imu_to_camera_;
      ctx.put(kPorts.imu, imu);
    }
  }
  return true;
}
GRASPFLOW_REGISTER_NODE(FreenectSourceNode);

std::vector<std::string> freenect_devices() {
  freenect_context* ctx = nullptr;
  if (freenect_init(&ctx, nullptr) < 0)
    throw std::runtime_error(fmt::format("libfreenect cannot start (USB unavailable): {}", kWhatToCheck));
  freenect_set_log_level(ctx, FREENECT_LOG_ERROR);
  const int n = freenect_num_devices(ctx);
  std::vector<std::string> out;
  for (int i = 0; i < n; ++i) out.push_back(fmt::format("freenect_source device {}: Kinect v1 (libfreenect)", i));
  freenect_shutdown(ctx);
  return out;
}

}  // namespace graspflow::sources
