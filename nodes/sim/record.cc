#include "sim/record.h"

#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "sim/simulator.h"
#include "io/tum_sequence.h"

namespace graspflow::sources {

int record_sequence(const RecordOptions& o) {
  namespace fs = std::filesystem;
  Scene first = load_scene(o.scene);
  const std::string cam_path = o.camera.empty() ? first.camera : o.camera;
  CameraModel camera = cam_path.empty() ? CameraModel{} : load_camera(cam_path);
  camera.noise.enabled = camera.noise.enabled && o.noise;
  std::vector<Scene> scenes;
  scenes.push_back(std::move(first));
  for (const auto& path : o.then) scenes.push_back(load_scene(path));
  if (o.frames)
    for (auto& s : scenes) s.frames = *o.frames;
  fs::create_directories(fs::path(o.out_dir) / "depth");
  std::ofstream depth(fs::path(o.out_dir) / "depth.txt");
  std::ofstream accel(fs::path(o.out_dir) / "accelerometer.txt");
  std::ofstream gyro(fs::path(o.out_dir) / "gyroscope.txt");
  std::ofstream truth(fs::path(o.out_dir) / "groundtruth.jsonl");
  std::ofstream cam(fs::path(o.out_dir) / "camera.yaml");
  if (!depth || !accel || !gyro || !truth || !cam)
    throw std::runtime_error(o.out_dir + ": cannot create the sequence files");
  std::string names = o.scene;
  for (const auto& path : o.then) names += " then " + path;
  const std::string header = fmt::format("# graspflow record: scene {} seed {} camera {}\n", names, o.seed,
                                         camera.name);
  depth << header << "# timestamp filename\n";
  accel << header << "# timestamp ax ay az (specific force, m/s^2, IMU frame)\n";
  gyro << header << "# timestamp wx wy wz (rad/s, IMU frame)\n";
  cam << format_tum_camera(camera.intrinsics, camera.depth_scale, camera.imu.imu_to_camera,
                           camera.rate_hz);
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
      depth << write_tum_depth(o.out_dir, static_cast<std::uint64_t>(written), stamp, f.depth,
                               camera.depth_scale)
            << "\n";
      accel << fmt::format("{:.6f} {:.6f} {:.6f} {:.6f}\n", stamp, f.imu.accel[0], f.imu.accel[1],
                           f.imu.accel[2]);
      gyro << fmt::format("{:.6f} {:.6f} {:.6f} {:.6f}\n", stamp, f.imu.gyro[0], f.imu.gyro[1],
                          f.imu.gyro[2]);
      truth << format_truth_line(static_cast<std::uint64_t>(written), stamp, f.truth) << "\n";
    }
    offset = last + every / camera.rate_hz;
  }
  for (std::ofstream* s : {&depth, &accel, &gyro, &truth, &cam}) {
    s->flush();
    if (!*s) throw std::runtime_error(o.out_dir + ": write failed");
  }
  return written;
}

}  // namespace graspflow::sources
