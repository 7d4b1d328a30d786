#include "builtin/realsense_bag_source.h"

#include <filesystem>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "graspflow/registry.h"
#include "io/camera_model.h"
#include "io/data_path.h"
#include "io/realsense_bag.h"
#include "io/tum_sequence.h"

namespace graspflow::sources {

namespace fs = std::filesystem;

void RealsenseBagSourceNode::Params::visit(ParamVisitor& v) {
  v.field("path", path, "a RealSense recording (.bag), or a folder holding one");
  v.field("depth_topic", depth_topic,
          "the depth images' topic ('' = the first /device_N/sensor_N/Depth_N/image/data)");
  v.field("accel_topic", accel_topic, "the accelerometer's topic ('' = the first .../Accel_N/imu/data)");
  v.field("gyro_topic", gyro_topic, "the gyroscope's topic ('' = the first .../Gyro_N/imu/data)");
  v.field("imu", imu, "read the accelerometer and gyroscope (false: frames carry no gravity)");
  v.field("camera", camera,
          "camera file for the range and noise model when no camera.yaml lies beside the bag "
          "(configs/cameras/realsense_d435.yaml)");
  v.field("min_range", min_range, "nearest valid depth (m) without camera.yaml or camera file",
          Limits::range(0, 100));
  v.field("max_range", max_range, "farthest valid depth (m) without camera.yaml or camera file",
          Limits::range(0, 100));
  v.field("imu_to_camera", imu_to_camera,
          "rotates the IMU's axes into the depth camera's (row-major 3x3; [] = camera.yaml's, else "
          "the identity: librealsense reports motion in the depth camera's axes)",
          Limits::range(-1, 1));
  v.field("max_imu_gap", max_imu_gap, "IMU samples farther than this (s) from a frame are not its",
          Limits::range(0, 10));
  v.field("realtime", realtime, "pace frames to their stamps");
}

NodeSpec RealsenseBagSourceNode::spec() {
  return NodeSpec("realsense_bag_source",
                  "Reads a RealSense recording (.bag: a ROS 1 bag in librealsense's layout) with its "
                  "accelerometer and gyroscope; reader for `--input FILE.bag` or a folder with one. A "
                  "depth image that cannot be decoded fails alone; the stream goes on.")
      .concurrency(Concurrency::kSerial)
      .state("the read position in the bag")
      .example(R"(- id: source
  type: realsense_bag_source
  params: {path: tests/data/realsense_table3/recording.bag})");
}

std::string bag_file_of(const std::string& path) {
  std::error_code ec;
  if (!fs::is_directory(path, ec)) return path;
  std::vector<fs::path> bags;
  for (const auto& e : fs::directory_iterator(path, ec))
    if (e.path().extension() == ".bag") bags.push_back(e.path());
  if (bags.empty()) throw ConfigError(path + ": no .bag file in this folder");
  if (bags.size() > 1)
    throw ConfigError(fmt::format("{}: {} .bag files in this folder; name one ({} ...)", path, bags.size(),
                                  bags.front().filename().string()));
  return bags.front().string();
}

bool RealsenseBagSourceNode::accepts_input(const std::string& path) {
  std::error_code ec;
  if (fs::is_regular_file(path, ec)) return fs::path(path).extension() == ".bag";
  if (!fs::is_directory(path, ec) || is_tum_folder(path)) return false;
  for (const auto& e : fs::directory_iterator(path, ec))
    if (e.path().extension() == ".bag") return true;
  return false;
}

RealsenseBagSourceNode::RealsenseBagSourceNode(const Params& p) : params_(p) {
  if (p.path.empty()) throw ConfigError("realsense_bag_source: 'path' is required");
  if (!p.imu_to_camera.empty())
    if (const std::string why = imu_to_camera_problem(p.imu_to_camera); !why.empty())
      throw ConfigError("realsense_bag_source: imu_to_camera: " + why);
  const std::string resolved = resolve_data_path(p.path);
  std::error_code ec;
  if (!fs::exists(resolved, ec)) throw ConfigError(p.path + ": does not exist");
  file_ = bag_file_of(resolved);
  BagTopics topics;
  topics.depth = p.depth_topic;
  topics.accel = p.accel_topic;
  topics.gyro = p.gyro_topic;
  topics.imu = p.imu;
  topics.max_imu_gap = p.max_imu_gap;
  try {
    reader_ = std::make_unique<RealsenseBagReader>(file_, topics);
  } catch (const std::runtime_error& e) {
    throw ConfigError(e.what());
  }
  const BagCamera& bag = reader_->camera();
  const BagStreams& streams = reader_->streams();
  // The range and noise: camera.yaml beside the bag, else the camera file.
  const fs::path folder = fs::path(file_).parent_path();
  const std::string yaml = (folder / "camera.yaml").string();
  const bool has_yaml = fs::exists(yaml, ec);
  camera_.min_range = p.min_range;
  camera_.max_range = p.max_range;
  if (has_yaml) {
    const SequenceCameraFile f = read_sequence_camera(yaml, camera_, 1.0 / bag.depth_units);
    camera_ = f.camera;
    if (f.imu_to_camera) imu_to_camera_ = *f.imu_to_camera;
    if (bag.has_intrinsics && (f.camera.width != bag.width || f.camera.height != bag.height ||
                               std::abs(f.camera.fx - bag.fx) > 1e-6 * bag.fx ||
                               std::abs(f.camera.fy - bag.fy) > 1e-6 * bag.fy))
      spdlog::warn("{}: camera.yaml says {}x{} fx {} fy {}, the bag's camera_info {}x{} fx {} fy {}: using the "
                   "bag's",
                   yaml, f.camera.width, f.camera.height, f.camera.fx, f.camera.fy, bag.width, bag.height,
                   bag.fx, bag.fy);
  } else if (!p.camera.empty()) {
    const CameraModel model = load_camera(p.camera);
    camera_ = model.intrinsics;
  }
  // The depth comes rounded to the bag's unit (with a camera.yaml, to its
  // depth_scale, which read_sequence_camera took).
  if (!has_yaml) camera_.noise.quantum = bag.depth_units;
  if (bag.has_intrinsics) {
    camera_.width = bag.width;
    camera_.height = bag.height;
    camera_.fx = bag.fx;
    camera_.fy = bag.fy;
    camera_.cx = bag.cx;
    camera_.cy = bag.cy;
  } else if (!has_yaml && p.camera.empty()) {
    throw ConfigError(file_ + ": no camera_info for " + streams.depth +
                      " (expected " + streams.depth.substr(0, streams.depth.rfind("/image/data")) +
                      "/info/camera_info); give the intrinsics in a camera.yaml beside the bag or a camera file "
                      "(`camera`)");
  }
  if (!(camera_.fx > 0 && camera_.fy > 0 && std::isfinite(camera_.cx) && std::isfinite(camera_.cy)))
    throw ConfigError(fmt::format("{}: camera_info gives fx {} fy {} cx {} cy {}: not a camera", file_, camera_.fx,
                                  camera_.fy, camera_.cx, camera_.cy));
  if (!(camera_.max_range > camera_.min_range))
    throw ConfigError(fmt::format("realsense_bag_source: max_range {} must exceed min_range {}", camera_.max_range,
                                  camera_.min_range));
  if (!p.imu_to_camera.empty()) std::copy(p.imu_to_camera.begin(), p.imu_to_camera.end(), imu_to_camera_.begin());
  if (!bag.has_units)
    spdlog::warn("{}: no 'Depth Units' option; taking librealsense's default of 1 mm per unit", file_);
  if (p.imu && streams.accel.empty())
    spdlog::warn("{}: no accelerometer stream (.../Accel_N/imu/data): frames carry no gravity", file_);
  // Ground truth, when a groundtruth.jsonl lies beside the bag.
  const std::string gt = (folder / "groundtruth.jsonl").string();
  if (fs::exists(gt, ec)) {
    truth_ = read_truth_lines(gt);
    if (truth_.size() != reader_->frames())
      throw ConfigError(fmt::format("{}: {} lines for {} depth frames in {}", gt, truth_.size(), reader_->frames(),
                                    file_));
  }
  spdlog::debug("{}: {} depth frames on {}, {}x{}, units {} m, accel '{}', gyro '{}'", file_, reader_->frames(),
                streams.depth, camera_.width, camera_.height, bag.depth_units, streams.accel, streams.gyro);
}

RealsenseBagSourceNode::~RealsenseBagSourceNode() = default;

bool RealsenseBagSourceNode::pull(Context& ctx) {
  BagFrame f;
  bool more = false;
  try {
    more = reader_->next(f);
  } catch (const std::exception& e) {
    throw NodeError(e.what());  // this frame fails; the next pull goes on
  }
  if (!more) {
    if (imu_gaps_ > 0)
      spdlog::warn("{}: {} frames had no accelerometer sample within {} s", file_, imu_gaps_, params_.max_imu_gap);
    return false;
  }
  ctx.set_stamp(f.stamp);
  if (!first_stamp_) first_stamp_ = f.stamp;
  if (params_.realtime) pacer_.wait(f.index, f.stamp - *first_stamp_, ctx);
  if (!truth_.empty() && f.index < truth_.size()) ctx.put(kPorts.truth, truth_[f.index]);
  if (f.accel) {
    ImuSample s;
    s.stamp = f.accel_stamp;
    s.accel = *f.accel;
    if (f.gyro) {
      s.gyro = *f.gyro;
      s.has_gyro = true;
    }
    s.imu_to_camera = imu_to_camera_;
    ctx.put(kPorts.imu, s);
  } else if (!reader_->streams().accel.empty()) {
    ++imu_gaps_;
  }
  if (f.width != camera_.width || f.height != camera_.height)
    throw NodeError(fmt::format("{}: depth frame {} is {}x{} but the camera is {}x{} (camera.yaml)", file_, f.index,
                                f.width, f.height, camera_.width, camera_.height));
  DepthFrame frame;
  frame.camera = camera_;
  frame.origin = fmt::format("{}#{}", file_, f.index);
  frame.depth = std::move(f.depth);
  frame.flags.resize(frame.depth.size());
  for (std::size_t k = 0; k < frame.depth.size(); ++k)
    frame.flags[k] = frame.depth[k] > 0 ? kPixelValid : kPixelNoReturn;
  ctx.put(kPorts.depth, std::move(frame));
  return true;
}
GRASPFLOW_REGISTER_NODE(RealsenseBagSourceNode);

}  // namespace graspflow::sources
