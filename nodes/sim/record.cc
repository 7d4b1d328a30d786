#include "sim/record.h"

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <optional>

#include "graspflow/diagnostics.h"
#include "graspflow/output_file.h"
#include "io/fakenect_dump.h"
#ifdef GRASPFLOW_HAVE_ROSBAG
#include "io/realsense_bag.h"
#endif
#include "sim/simulator.h"
#include "io/tum_sequence.h"

namespace graspflow::sources {

namespace {

/// The simulated IMU's specific force in the Kinect accelerometer's counts.
std::vector<std::int16_t> kinect_counts(const Vec3& accel, const Mat3& imu_to_camera) {
  using RowMajor3 = Eigen::Matrix<double, 3, 3, Eigen::RowMajor>;
  // IMU frame -> camera frame -> the Kinect's axes (kKinectImuToCamera^T).
  const Eigen::Vector3d f = Eigen::Map<const RowMajor3>(kKinectImuToCamera.data()).transpose() *
                            Eigen::Map<const RowMajor3>(imu_to_camera.data()) *
                            Eigen::Map<const Eigen::Vector3d>(accel.data());
  std::vector<std::int16_t> out(3);
  for (int k = 0; k < 3; ++k)
    out[k] = static_cast<std::int16_t>(std::clamp(std::round(f[k] / kGravity * kCountsPerG), -32768.0, 32767.0));
  return out;
}

// Writes the sequence into `dir` (created).
int write_sequence(const RecordOptions& o, const std::string& dir, std::vector<Scene> scenes,
                   const CameraModel& camera) {
  namespace fs = std::filesystem;
  const bool fakenect = o.format == "fakenect";
  const bool bag = o.format == "realsense";
  const bool tum = !fakenect && !bag;
  std::optional<FakenectWriter> dump;
  if (fakenect) dump.emplace(dir, kKinectClockHz);
  else if (bag) fs::create_directories(dir);
  else fs::create_directories(fs::path(dir) / "depth");
#ifdef GRASPFLOW_HAVE_ROSBAG
  std::optional<RealsenseBagWriter> bag_writer;
  if (bag) {
    BagCamera bc;
    bc.has_intrinsics = bc.has_units = true;
    bc.width = camera.intrinsics.width;
    bc.height = camera.intrinsics.height;
    bc.fx = camera.intrinsics.fx;
    bc.fy = camera.intrinsics.fy;
    bc.cx = camera.intrinsics.cx;
    bc.cy = camera.intrinsics.cy;
    bc.depth_units = 1.0 / camera.depth_scale;  // as a TUM PNG quantises: the same frames
    bag_writer.emplace((fs::path(dir) / "recording.bag").string(), bc);
  }
#endif
  std::ofstream depth, accel, gyro;
  if (tum) {
    depth.open(fs::path(dir) / "depth.txt");
    accel.open(fs::path(dir) / "accelerometer.txt");
    gyro.open(fs::path(dir) / "gyroscope.txt");
  }
  std::ofstream truth(fs::path(dir) / "groundtruth.jsonl");
  std::ofstream cam(fs::path(dir) / "camera.yaml");
  if ((tum && (!depth || !accel || !gyro)) || !truth || !cam)
    throw std::runtime_error(o.out_dir + ": cannot create the sequence files");
  std::string names = o.scene;
  for (const auto& path : o.then) names += " then " + path;
  const std::string header = fmt::format("# graspflow record: scene {} seed {} camera {}\n", names, o.seed,
                                         camera.name);
  if (tum) {
    depth << header << "# timestamp filename\n";
    accel << header << "# timestamp ax ay az (specific force, m/s^2, IMU frame)\n";
    gyro << header << "# timestamp wx wy wz (rad/s, IMU frame)\n";
  }
  // A dump's accelerometer is the Kinect's, in its own axes.
  cam << format_tum_camera(camera.intrinsics, camera.depth_scale,
                           fakenect ? Mat3(kKinectImuToCamera) : camera.imu.imu_to_camera, camera.rate_hz);
  const int every = std::max(1, o.every);
  int written = 0;
  double offset = 0.0;  // stamp of the segment's first frame
  for (std::size_t seg = 0; seg < scenes.size(); ++seg) {
    const Simulator sim(std::move(scenes[seg]), camera, o.seed + seg);
    double last = offset;
    for (int k = 0; k * every < sim.frames(); ++k, ++written) {
      const SimFrame f = sim.frame(k * every);
      const double stamp = offset + f.stamp;
      last = stamp;
      truth << format_truth_line(static_cast<std::uint64_t>(written), stamp, f.truth) << "\n";
      if (fakenect) {
        dump->add(stamp, f.depth.depth, kinect_counts(f.imu.accel, camera.imu.imu_to_camera));
        continue;
      }
#ifdef GRASPFLOW_HAVE_ROSBAG
      if (bag) {
        // Invalid pixels (flags) carry no depth, as in a PNG.
        std::vector<float> z = f.depth.depth;
        for (std::size_t px = 0; px < z.size(); ++px)
          if (!f.depth.flags.empty() && f.depth.flags[px] != kPixelValid) z[px] = 0;
        bag_writer->add_depth(stamp, z);
        bag_writer->add_accel(stamp, f.imu.accel);
        bag_writer->add_gyro(stamp, f.imu.gyro);
        continue;
      }
#endif
      depth << write_tum_depth(dir, static_cast<std::uint64_t>(written), stamp, f.depth,
                               camera.depth_scale)
            << "\n";
      accel << fmt::format("{:.6f} {:.6f} {:.6f} {:.6f}\n", stamp, f.imu.accel[0], f.imu.accel[1],
                           f.imu.accel[2]);
      gyro << fmt::format("{:.6f} {:.6f} {:.6f} {:.6f}\n", stamp, f.imu.gyro[0], f.imu.gyro[1],
                          f.imu.gyro[2]);
    }
    offset = last + every / camera.rate_hz;
  }
  if (dump) dump->finish();
#ifdef GRASPFLOW_HAVE_ROSBAG
  if (bag_writer) bag_writer->finish();
#endif
  for (std::ofstream* s : {&depth, &accel, &gyro, &truth, &cam}) {
    if (!s->is_open()) continue;
    s->flush();
    if (!*s) throw std::runtime_error(o.out_dir + ": write failed");
  }
  return written;
}

}  // namespace

int record_sequence(const RecordOptions& o) {
  namespace fs = std::filesystem;
  if (o.format != "tum" && o.format != "fakenect" && o.format != "realsense")
    throw std::invalid_argument("record format '" + o.format + "': tum, fakenect or realsense");
#ifndef GRASPFLOW_HAVE_ROSBAG
  if (o.format == "realsense")
    throw std::invalid_argument(
        "record format 'realsense': this build has no rosbag support (apt-get install librosbag-storage-dev "
        "libsensor-msgs-dev, then rebuild)");
#endif
  Scene first = load_scene(o.scene);
  const std::string cam_path = o.camera.empty() ? first.camera : o.camera;
  CameraModel camera = cam_path.empty() ? CameraModel{} : load_camera(cam_path);
  camera.noise.enabled = camera.noise.enabled && o.noise;
  std::vector<Scene> scenes;
  scenes.push_back(std::move(first));
  for (const auto& path : o.then) scenes.push_back(load_scene(path));
  if (o.frames)
    for (auto& s : scenes) s.frames = *o.frames;
  const bool fakenect = o.format == "fakenect";
  if (fakenect && (camera.intrinsics.width != kKinectWidth || camera.intrinsics.height != kKinectHeight))
    throw std::invalid_argument(fmt::format(
        "a fakenect dump holds {}x{} Kinect v1 frames; camera '{}' is {}x{} (--camera "
        "configs/cameras/kinect_v1.yaml)",
        kKinectWidth, kKinectHeight, camera.name, camera.intrinsics.width, camera.intrinsics.height));
  // Written into a folder beside the destination and moved into place when
  // complete: a failed or interrupted record leaves no half recording, and an
  // existing one is replaced only when asked (overwrite) and only by a whole one.
  const fs::path final_dir = fs::path(o.out_dir);
  // The error_code overloads: a path the file system cannot look at (a name
  // too long) is the --out error, not an uncaught filesystem_error.
  std::error_code out_ec;
  const bool there = fs::exists(final_dir, out_ec);
  if (!out_ec && there) {
    const bool folder = fs::is_directory(final_dir, out_ec);
    if (!out_ec && !folder) throw ConfigError(o.out_dir + ": exists and is not a folder");
  }
  if (!out_ec && there && !o.overwrite) {
    const bool empty = fs::is_empty(final_dir, out_ec);
    if (!out_ec && !empty)
      throw ConfigError(o.out_dir + ": exists and is not empty; record into a new folder, or --overwrite to "
                                    "replace it");
  }
  if (out_ec) throw ConfigError("--out " + o.out_dir + ": " + out_ec.message());
  const fs::path parent = final_dir.has_parent_path() ? final_dir.parent_path() : fs::path(".");
  try {
    check_folder_creatable(parent.string());
  } catch (const std::exception& e) {
    throw ConfigError("--out " + o.out_dir + ": " + e.what());
  }
  create_folder(parent.string());
  const std::string tag = fmt::format(".{}.{}", ::getpid(), std::chrono::steady_clock::now().time_since_epoch().count());
  const fs::path partial = parent / (final_dir.filename().string() + ".partial" + tag);
  int written = 0;
  try {
    written = write_sequence(o, partial.string(), std::move(scenes), camera);
    if (fs::exists(final_dir)) {
      const fs::path old = parent / (final_dir.filename().string() + ".old" + tag);
      fs::rename(final_dir, old);
      fs::rename(partial, final_dir);
      fs::remove_all(old);
    } else {
      fs::rename(partial, final_dir);
    }
  } catch (...) {
    std::error_code ec;
    fs::remove_all(partial, ec);
    throw;
  }
  return written;
}

}  // namespace graspflow::sources
