#include "builtin/source_nodes.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <filesystem>
#include <thread>

#include "graspflow/registry.h"
#include "io/data_path.h"

namespace graspflow::sources {

void Pacer::wait(std::uint64_t frame, double offset_s, Context& ctx) {
  const auto now = std::chrono::steady_clock::now();
  if (frame == 0) start_ = now;
  const auto due = start_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                std::chrono::duration<double>(offset_s));
  if (due > now) std::this_thread::sleep_until(due);
  ctx.arrived();
}

// ---------------------------------------------------------------- sim_source

void SimSourceNode::Params::visit(ParamVisitor& v) {
  v.field("scene", scene, "scene file (configs/scenes/*.yaml)");
  v.field("camera", camera, "camera file; empty = the scene's camera");
  v.field("frames", frames, "frames to render; 0 = the scene's count", Limits::at_least(0));
  v.field("seed", seed, "noise, tremor and IMU seed");
  v.field("noise", noise, "add time-of-flight noise and invalid pixels");
  v.field("realtime", realtime, "pace frames to the camera rate, like a live camera");
  v.field("every", every, "keep every n-th frame: the same trajectory at rate / n",
          Limits::range(1, 1000));
}

NodeSpec SimSourceNode::spec() {
  return NodeSpec("sim_source",
                  "Simulated wrist camera: ray-cast ToF depth with the paper's noise, "
                  "accelerometer + gyro, and ground truth, along the scene's trajectory.")
      .concurrency(Concurrency::kSerial)
      .state("the next frame number")
      .example(R"(- id: source
  type: sim_source
  params: {scene: configs/scenes/table_objects.yaml, frames: 3, seed: 1})");
}

SimSourceNode::SimSourceNode(const Params& p) : params_(p) {
  Scene scene = load_scene(p.scene);
  const std::string cam_path = p.camera.empty() ? scene.camera : p.camera;
  CameraModel camera = cam_path.empty() ? CameraModel{} : load_camera(cam_path);
  camera.noise.enabled = camera.noise.enabled && p.noise;
  if (p.frames > 0) scene.frames = static_cast<int>(p.frames);
  sim_ = std::make_unique<Simulator>(std::move(scene), std::move(camera),
                                     static_cast<std::uint64_t>(p.seed));
}

bool SimSourceNode::pull(Context& ctx) {
  const auto every = static_cast<std::uint64_t>(params_.every);
  if (next_ * every >= static_cast<std::uint64_t>(sim_->frames())) return false;
  const std::uint64_t i = next_++;
  const int index = static_cast<int>(i * every);
  if (params_.realtime) pacer_.wait(i, static_cast<double>(index) / sim_->camera().rate_hz, ctx);
  SimFrame f = sim_->frame(index);
  ctx.set_stamp(f.stamp);
  ctx.put(kPorts.depth, std::move(f.depth));
  ctx.put(kPorts.imu, std::move(f.imu));
  ctx.put(kPorts.truth, std::move(f.truth));
  return true;
}
GRASPFLOW_REGISTER_NODE(SimSourceNode);

// ---------------------------------------------------------------- tum_source

void TumSourceNode::Params::visit(ParamVisitor& v) {
  v.field("path", path, "sequence folder (depth.txt, depth/, accelerometer.txt, camera.yaml)");
  v.field("width", width, "image width without camera.yaml", Limits::range(1, 8192));
  v.field("height", height, "image height without camera.yaml", Limits::range(1, 8192));
  v.field("fx", fx, "focal length x (px) without camera.yaml", Limits::at_least(1e-3));
  v.field("fy", fy, "focal length y (px) without camera.yaml", Limits::at_least(1e-3));
  v.field("cx", cx, "principal point x (px) without camera.yaml");
  v.field("cy", cy, "principal point y (px) without camera.yaml");
  v.field("depth_scale", depth_scale, "PNG value per metre without camera.yaml",
          Limits::at_least(1e-6));
  v.field("min_range", min_range, "camera range (m) without camera.yaml", Limits::at_least(0));
  v.field("max_range", max_range, "camera range (m) without camera.yaml", Limits::at_least(0));
  v.field("max_accel_gap", max_accel_gap,
          "accelerometer samples farther than this (s) from a frame are not used",
          Limits::at_least(0));
  v.field("realtime", realtime, "pace frames to their timestamps");
}

NodeSpec TumSourceNode::spec() {
  return NodeSpec("tum_source",
                  "Reads a depth sequence in the TUM RGB-D layout (docs/formats.md §1); reader for "
                  "`--input FOLDER`. A frame whose PNG is bad fails alone; the stream goes on.")
      .concurrency(Concurrency::kSerial)
      .state("the read position in the sequence")
      .example(R"(- id: source
  type: tum_source
  params: {path: tests/data/tum_table3})");
}

TumSourceNode::TumSourceNode(const Params& p) : params_(p) {
  if (p.path.empty()) throw ConfigError("tum_source: 'path' is required");
  CameraIntrinsics fallback{p.width, p.height, p.fx, p.fy, p.cx, p.cy, p.min_range, p.max_range, {}};
  seq_ = open_tum(resolve_data_path(p.path), fallback, p.depth_scale);
  if (seq_.accel.empty())
    spdlog::warn("{}: no accelerometer.txt: frames carry no gravity", p.path);
}

bool TumSourceNode::pull(Context& ctx) {
  if (next_ >= seq_.depth.size()) {
    if (imu_gaps_ > 0)
      spdlog::warn("{}: {} frames had no accelerometer sample within {} s", params_.path,
                   imu_gaps_, params_.max_accel_gap);
    return false;
  }
  const std::size_t i = next_++;
  const TumDepthEntry& e = seq_.depth[i];
  ctx.set_stamp(e.stamp);
  if (params_.realtime) pacer_.wait(i, e.stamp - seq_.depth[0].stamp, ctx);
  if (!seq_.truth.empty()) ctx.put(kPorts.truth, seq_.truth[i]);
  if (auto imu = tum_imu_at(seq_, e.stamp, params_.max_accel_gap)) {
    ctx.put(kPorts.imu, *imu);
  } else if (!seq_.accel.empty()) {
    ++imu_gaps_;
  }
  try {
    ctx.put(kPorts.depth, read_tum_depth(seq_, i));
  } catch (const std::exception& ex) {
    throw NodeError(ex.what());  // this frame fails; the next pull goes on
  }
  return true;
}
GRASPFLOW_REGISTER_NODE(TumSourceNode);

// ---------------------------------------------------------------- pcd_source

void PcdSourceNode::Params::visit(ParamVisitor& v) {
  v.field("path", path, "a .pcd file or a folder of them (read in name order)");
  v.field("gravity", gravity,
          "gravity direction (unit, pointing down) in the camera frame; [0,0,0] = unknown");
  v.field("width", width, "image width for unorganized clouds", Limits::range(1, 8192));
  v.field("height", height, "image height for unorganized clouds", Limits::range(1, 8192));
  v.field("fx", fx, "focal length x for unorganized clouds", Limits::at_least(1e-3));
  v.field("fy", fy, "focal length y for unorganized clouds", Limits::at_least(1e-3));
  v.field("cx", cx, "principal point x for unorganized clouds");
  v.field("cy", cy, "principal point y for unorganized clouds");
  v.field("frame_hz", frame_hz, "frame stamps are index / frame_hz", Limits::at_least(1e-3));
}

NodeSpec PcdSourceNode::spec() {
  return NodeSpec("pcd_source",
                  "Reads PCD files (organized or not) as depth frames; reader for "
                  "`--input FILE.pcd|FOLDER`. PCD has no IMU: gravity comes from a parameter.")
      .concurrency(Concurrency::kSerial)
      .state("the next file")
      .example(R"(- id: source
  type: pcd_source
  params: {path: tests/data/real/frame_20121214T142255.814212.pcd,
           gravity: [-0.0693, 0.6900, 0.7205]})");
}

bool PcdSourceNode::accepts_input(const std::string& path) {
  std::error_code ec;
  namespace fs = std::filesystem;
  if (fs::is_regular_file(path, ec)) return fs::path(path).extension() == ".pcd";
  if (!fs::is_directory(path, ec) || is_tum_folder(path)) return false;
  for (const auto& e : fs::directory_iterator(path, ec))
    if (e.path().extension() == ".pcd") return true;
  return false;
}

PcdSourceNode::PcdSourceNode(const Params& p) : params_(p) {
  if (p.path.empty()) throw ConfigError("pcd_source: 'path' is required");
  files_ = list_pcd_files(resolve_data_path(p.path));
  const double g = std::sqrt(p.gravity[0] * p.gravity[0] + p.gravity[1] * p.gravity[1] +
                             p.gravity[2] * p.gravity[2]);
  if (g > 0 && std::abs(g - 1.0) > 0.05)
    spdlog::warn("pcd_source: gravity {} is not a unit vector; it is normalised", g);
  if (g > 0) down_ = Vec3{p.gravity[0] / g, p.gravity[1] / g, p.gravity[2] / g};
}

bool PcdSourceNode::pull(Context& ctx) {
  if (next_ >= files_.size()) return false;
  const std::size_t i = next_++;
  ctx.set_stamp(static_cast<double>(i) / params_.frame_hz);
  if (down_) {
    ImuSample s;  // at rest the accelerometer reads 9.81 m/s^2 opposite to gravity
    for (int k = 0; k < 3; ++k) s.accel[k] = -9.81 * (*down_)[k];
    s.stamp = ctx.stamp();
    ctx.put(kPorts.imu, s);
  }
  PcdLoadOptions options;
  options.unorganized_camera = {params_.width, params_.height, params_.fx, params_.fy,
                                params_.cx,    params_.cy,     0.0,        1e9,        {}};
  try {
    ctx.put(kPorts.depth, load_pcd_frame(files_[i], options));
  } catch (const std::exception& ex) {
    throw NodeError(ex.what());
  }
  return true;
}
GRASPFLOW_REGISTER_NODE(PcdSourceNode);

}  // namespace graspflow::sources
