#include "io/camera_model.h"

#include <cmath>
#include <numbers>

#include <cstdlib>
#include <filesystem>

#include "io/data_path.h"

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

void NoiseModel::visit(ParamVisitor& v) {
  v.field("enabled", enabled, "simulate depth noise at all");
  v.field("std_at_30cm", std_at_30cm, "Gaussian std of depth at 30 cm (m)", Limits::range(0, 0.5));
  v.field("std_at_90cm", std_at_90cm, "... at 90 cm; linear in between and beyond (m)", Limits::range(0, 0.5));
  v.field("wave_amplitude", wave_amplitude, "spatially correlated wave error amplitude (m)",
          Limits::range(0, 0.5));
  v.field("wave_period_px", wave_period_px, "its spatial period (px)", Limits::at_least(1));
  v.field("wave_drift", wave_drift, "its phase change per frame (rad)");
  v.field("grazing_cos", grazing_cos, "below this cos(incidence) the return is too weak",
          Limits::range(0, 1));
  v.field("far_dropout", far_dropout, "probability of a low-amplitude dropout at max range",
          Limits::range(0, 1));
  v.field("flying_threshold", flying_threshold, "depth jump to a neighbour that makes a flying pixel (m)",
          Limits::at_least(0));
  v.field("flying_flagged", flying_flagged, "share of flying pixels the camera flags", Limits::range(0, 1));
  v.field("reflective_saturation", reflective_saturation,
          "probability that a reflective surface pixel saturates", Limits::range(0, 1));
}

void ImuModel::visit(ParamVisitor& v) {
  v.field("accel_noise_std", accel_noise_std, "accelerometer noise per sample (m/s^2)", Limits::at_least(0));
  v.field("accel_bias_std", accel_bias_std, "per-sequence accelerometer bias (m/s^2)", Limits::at_least(0));
  v.field("gyro_noise_std", gyro_noise_std, "gyro noise per sample (rad/s)", Limits::at_least(0));
  v.field("gyro_bias_std", gyro_bias_std, "per-sequence gyro bias (rad/s)", Limits::at_least(0));
}

namespace {

// The top level of a camera file. NaN: not given (derived from other keys).
struct CameraFields {
  std::string name;
  std::string description;
  int width = 160, height = 120;
  double hfov_deg = std::nan(""), vfov_deg = std::nan("");
  double fx = std::nan(""), fy = std::nan(""), cx = std::nan(""), cy = std::nan("");
  double min_range = 0.05, max_range = 1.0, rate_hz = 60.0, depth_scale = 5000.0;
  std::vector<double> imu_to_camera;
  void visit(ParamVisitor& v) {
    v.field("name", name, "camera name");
    v.field("description", description, "free text");
    v.field("width", width, "image width (px)", Limits::range(1, 8192));
    v.field("height", height, "image height (px)", Limits::range(1, 8192));
    v.field("hfov_deg", hfov_deg, "horizontal field of view (deg); gives fx", Limits::range(1, 179));
    v.field("vfov_deg", vfov_deg, "vertical field of view (deg); gives fy", Limits::range(1, 179));
    v.field("fx", fx, "focal length (px), when no field of view is given", Limits::range(1e-3, 1e6));
    v.field("fy", fy, "focal length (px)", Limits::range(1e-3, 1e6));
    v.field("cx", cx, "principal point (px; default: the image centre)", Limits::range(-1e5, 1e5));
    v.field("cy", cy, "principal point (px; default: the image centre)", Limits::range(-1e5, 1e5));
    v.field("min_range", min_range, "nearest valid depth (m)", Limits::range(0, 100));
    v.field("max_range", max_range, "farthest valid depth (m)", Limits::range(0, 100));
    v.field("rate_hz", rate_hz, "frame rate (Hz)", Limits::range(1e-3, 10000));
    v.field("depth_scale", depth_scale, "PNG value per metre", Limits::range(1e-3, 1e9));
    v.field("imu_to_camera", imu_to_camera, "3x3 rotation, row-major (9 numbers)", Limits::range(-1, 1));
  }
};

}  // namespace

CameraModel load_camera(const std::string& given) {
  const std::string path = resolve_data_path(given);
  ConfigFile file(path, "camera");
  const ConfigSection root = file.root();
  CameraModel cam;
  CameraFields f;
  f.name = cam.name;
  root.read(f, {"noise", "imu"});
  if (auto noise = root.section("noise")) noise->read(cam.noise);
  if (auto imu = root.section("imu")) imu->read(cam.imu);
  file.check();  // the checks below need the values read
  cam.name = f.name;
  CameraIntrinsics& in = cam.intrinsics;
  in.width = f.width;
  in.height = f.height;
  const double deg = std::numbers::pi / 180.0;
  if (!std::isnan(f.hfov_deg) || !std::isnan(f.vfov_deg)) {
    if (std::isnan(f.hfov_deg) || std::isnan(f.vfov_deg))
      root.error(std::isnan(f.hfov_deg) ? "vfov_deg" : "hfov_deg", "give both hfov_deg and vfov_deg");
    if (!std::isnan(f.fx) || !std::isnan(f.fy))
      root.error(!std::isnan(f.fx) ? "fx" : "fy", "give either fields of view or fx/fy, not both");
    in.fx = 0.5 * in.width / std::tan(0.5 * f.hfov_deg * deg);
    in.fy = 0.5 * in.height / std::tan(0.5 * f.vfov_deg * deg);
  } else {
    if (std::isnan(f.fx) != std::isnan(f.fy)) root.error(std::isnan(f.fx) ? "fy" : "fx", "give both fx and fy");
    if (!std::isnan(f.fx)) in.fx = f.fx;
    if (!std::isnan(f.fy)) in.fy = f.fy;
  }
  in.cx = std::isnan(f.cx) ? 0.5 * (in.width - 1) : f.cx;
  in.cy = std::isnan(f.cy) ? 0.5 * (in.height - 1) : f.cy;
  in.min_range = f.min_range;
  in.max_range = f.max_range;
  if (!(in.max_range > in.min_range))
    root.error("max_range", "max_range (" + std::to_string(in.max_range) + ") must exceed min_range (" +
                                std::to_string(in.min_range) + ")");
  cam.rate_hz = f.rate_hz;
  cam.depth_scale = f.depth_scale;
  if (!f.imu_to_camera.empty()) {
    if (f.imu_to_camera.size() != 9) root.error("imu_to_camera", "imu_to_camera needs 9 numbers");
    else std::copy(f.imu_to_camera.begin(), f.imu_to_camera.end(), cam.imu.imu_to_camera.begin());
  }
  file.check();
  return cam;
}

}  // namespace graspflow::sources
