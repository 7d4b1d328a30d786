#include "io/camera_model.h"

#include <cmath>
#include <numbers>

#include <cstdlib>
#include <filesystem>

#include "io/yaml_util.h"

namespace graspflow::sources {

std::string resolve_data_path(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (path.empty() || fs::path(path).is_absolute() || fs::exists(path, ec)) return path;
  std::vector<std::string> roots;
  if (const char* env = std::getenv("GRASPFLOW_DATA_DIR")) roots.push_back(env);
  roots.push_back(GRASPFLOW_SOURCE_DATA_DIR);
  roots.push_back(GRASPFLOW_INSTALL_DATA_DIR);
  for (const auto& root : roots) {
    const fs::path candidate = fs::path(root) / path;
    if (fs::exists(candidate, ec)) return candidate.string();
  }
  return path;  // the caller reports it missing, under the name it was given
}

double NoiseModel::std_at(double z) const {
  const double slope = (std_at_90cm - std_at_30cm) / 0.6;
  return std::max(0.25 * std_at_30cm, std_at_30cm + slope * (z - 0.3));
}

CameraModel load_camera(const std::string& given) {
  const std::string path = resolve_data_path(given);
  const YAML::Node root = load_yaml_file(path, "camera");
  if (!root.IsMap()) throw ConfigError(path + ": a camera file must be a mapping");
  check_keys(root,
             {"name", "width", "height", "hfov_deg", "vfov_deg", "fx", "fy", "cx", "cy",
              "min_range", "max_range", "rate_hz", "depth_scale", "imu_to_camera", "noise", "imu",
              "description"},
             path, "camera file");
  CameraModel cam;
  cam.name = read_value<std::string>(root, "name", cam.name, path);
  CameraIntrinsics& in = cam.intrinsics;
  in.width = read_value<int>(root, "width", in.width, path);
  in.height = read_value<int>(root, "height", in.height, path);
  if (in.width <= 0 || in.height <= 0 || in.width > 8192 || in.height > 8192)
    throw ConfigError(where(root["width"], path) + ": image size must be 1..8192");
  const double deg = std::numbers::pi / 180.0;
  if (root["hfov_deg"]) {
    const double h = read_value<double>(root, "hfov_deg", 90, path);
    const double v = read_value<double>(root, "vfov_deg", 68, path);
    if (!(h > 1 && h < 179 && v > 1 && v < 179))
      throw ConfigError(where(root["hfov_deg"], path) + ": fields of view must be in (1, 179) deg");
    in.fx = 0.5 * in.width / std::tan(0.5 * h * deg);
    in.fy = 0.5 * in.height / std::tan(0.5 * v * deg);
  } else {
    in.fx = read_value<double>(root, "fx", in.fx, path);
    in.fy = read_value<double>(root, "fy", in.fy, path);
  }
  in.cx = read_value<double>(root, "cx", 0.5 * (in.width - 1), path);
  in.cy = read_value<double>(root, "cy", 0.5 * (in.height - 1), path);
  in.min_range = read_value<double>(root, "min_range", in.min_range, path);
  in.max_range = read_value<double>(root, "max_range", in.max_range, path);
  if (!(in.min_range >= 0 && in.max_range > in.min_range))
    throw ConfigError(path + ": need 0 <= min_range < max_range");
  cam.rate_hz = read_value<double>(root, "rate_hz", cam.rate_hz, path);
  cam.depth_scale = read_value<double>(root, "depth_scale", cam.depth_scale, path);
  if (!(cam.rate_hz > 0) || !(cam.depth_scale > 0))
    throw ConfigError(path + ": rate_hz and depth_scale must be positive");
  if (const YAML::Node r = root["imu_to_camera"]) {
    const auto v = read_value<std::vector<double>>(root, "imu_to_camera", {}, path);
    if (v.size() != 9) throw ConfigError(where(r, path) + ": imu_to_camera needs 9 numbers");
    std::copy(v.begin(), v.end(), cam.imu.imu_to_camera.begin());
  }
  if (const YAML::Node n = root["noise"]) {
    check_keys(n,
               {"enabled", "std_at_30cm", "std_at_90cm", "wave_amplitude", "wave_period_px",
                "wave_drift", "grazing_cos", "far_dropout", "flying_threshold", "flying_flagged",
                "reflective_saturation"},
               path, "noise");
    NoiseModel& m = cam.noise;
    m.enabled = read_value<bool>(n, "enabled", m.enabled, path);
    m.std_at_30cm = read_value<double>(n, "std_at_30cm", m.std_at_30cm, path);
    m.std_at_90cm = read_value<double>(n, "std_at_90cm", m.std_at_90cm, path);
    m.wave_amplitude = read_value<double>(n, "wave_amplitude", m.wave_amplitude, path);
    m.wave_period_px = read_value<double>(n, "wave_period_px", m.wave_period_px, path);
    m.wave_drift = read_value<double>(n, "wave_drift", m.wave_drift, path);
    m.grazing_cos = read_value<double>(n, "grazing_cos", m.grazing_cos, path);
    m.far_dropout = read_value<double>(n, "far_dropout", m.far_dropout, path);
    m.flying_threshold = read_value<double>(n, "flying_threshold", m.flying_threshold, path);
    m.flying_flagged = read_value<double>(n, "flying_flagged", m.flying_flagged, path);
    m.reflective_saturation =
        read_value<double>(n, "reflective_saturation", m.reflective_saturation, path);
  }
  if (const YAML::Node n = root["imu"]) {
    check_keys(n, {"accel_noise_std", "accel_bias_std", "gyro_noise_std", "gyro_bias_std"}, path,
               "imu");
    ImuModel& m = cam.imu;
    m.accel_noise_std = read_value<double>(n, "accel_noise_std", m.accel_noise_std, path);
    m.accel_bias_std = read_value<double>(n, "accel_bias_std", m.accel_bias_std, path);
    m.gyro_noise_std = read_value<double>(n, "gyro_noise_std", m.gyro_noise_std, path);
    m.gyro_bias_std = read_value<double>(n, "gyro_bias_std", m.gyro_bias_std, path);
  }
  return cam;
}

}  // namespace graspflow::sources
