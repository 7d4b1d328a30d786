#include "io/camera_model.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <set>

#include <spdlog/spdlog.h>

#include "io/data_path.h"

namespace graspflow::sources {

namespace {
std::vector<std::string> data_roots() {
  std::vector<std::string> roots;
  if (const char* env = std::getenv("GRASPFLOW_DATA_DIR")) roots.push_back(env);
  roots.push_back(GRASPFLOW_SOURCE_DATA_DIR);
  roots.push_back(GRASPFLOW_INSTALL_DATA_DIR);
  return roots;
}
}  // namespace

void require_data_file(const std::string& given, const std::string& resolved, const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(resolved, ec)) return;
  std::vector<std::string> searched{fs::absolute(given, ec).lexically_normal().string()};
  if (!fs::path(given).is_absolute())
    for (const auto& root : data_roots()) {
      const std::string p = (fs::path(root) / given).lexically_normal().string();
      if (std::find(searched.begin(), searched.end(), p) == searched.end()) searched.push_back(p);
    }
  std::string places;
  for (const auto& p : searched) places += (places.empty() ? "" : ", ") + p;
  throw ConfigError(given + ": cannot open " + what + " file: no such file (looked in: " + places +
                    "; GRASPFLOW_DATA_DIR adds a place)");
}

std::string resolve_data_path(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (path.empty() || fs::path(path).is_absolute()) return path;
  const std::vector<std::string> roots = data_roots();
  if (fs::exists(path, ec)) {
    // The working directory wins, but not silently over a shipped file of the
    // same name (a stray configs/scenes/x.yaml would change every result).
    for (const auto& root : roots) {
      const fs::path shipped = fs::path(root) / path;
      if (fs::exists(shipped, ec) && !fs::equivalent(shipped, path, ec)) {
        static std::mutex mutex;
        static std::set<std::string> told;
        std::lock_guard lock(mutex);
        if (told.insert(path).second)
          spdlog::warn("{}: using the file in the working directory ({}), not {}", path,
                       fs::absolute(path, ec).string(), shipped.string());
        break;
      }
    }
    return path;
  }
  for (const auto& root : roots) {
    const fs::path candidate = fs::path(root) / path;
    if (fs::exists(candidate, ec)) return candidate.string();
  }
  return path;  // the caller reports it missing, under the name it was given
}

DepthNoise NoiseModel::gaussian() const {
  DepthNoise n;
  if (sigma0 >= 0 || sigma1 >= 0 || sigma2 >= 0) {
    n.sigma0 = std::max(0.0, sigma0);
    n.sigma1 = std::max(0.0, sigma1);
    n.sigma2 = std::max(0.0, sigma2);
    return n;
  }
  n.sigma1 = (std_at_90cm - std_at_30cm) / 0.6;  // linear through the 30 and 90 cm figures
  n.sigma0 = std_at_30cm - 0.3 * n.sigma1;
  return n;
}

double NoiseModel::std_at(double z) const {
  if (sigma0 >= 0 || sigma1 >= 0 || sigma2 >= 0) return gaussian().at(z);
  return std::max(0.25 * std_at_30cm, std_at_30cm + gaussian().sigma1 * (z - 0.3));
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
          "probability that a reflective surface pixel saturates (or, without a return of its own, "
          "has no depth: shiny surfaces under structured light and stereo)",
          Limits::range(0, 1));
  v.field("sigma0", sigma0, "sigma(z) = sigma0 + sigma1 z + sigma2 z^2 instead of the 30/90 cm line: constant (m)",
          Limits::range(-1, 0.5));
  v.field("sigma1", sigma1, "... linear term", Limits::range(-1, 0.5));
  v.field("sigma2", sigma2, "... quadratic term (1/m)", Limits::range(-1, 0.5));
  v.field("baseline", baseline, "projector or second camera offset along the image x axis (m)",
          Limits::range(0, 1));
  v.field("shadow", shadow, "no depth where the projector / second camera does not see the point (needs baseline)");
  v.field("disparity_step_px", disparity_step_px,
          "disparity quantization step (px; needs baseline): depth in steps of z^2 step / (fx baseline)",
          Limits::range(0, 4));
  v.field("edge_bleed_px", edge_bleed_px, "background pixels beside a silhouette that take the foreground's depth",
          Limits::range(0, 64));
  v.field("streak_rate", streak_rate, "probability per silhouette pixel of a streak of mixed depths",
          Limits::range(0, 1));
  v.field("streak_length_px", streak_length_px, "streak length (px)", Limits::range(1, 256));
  v.field("multipath", multipath, "time of flight: extra depth at a concave corner (m)", Limits::range(0, 0.2));
  v.field("multipath_px", multipath_px, "the corner's reach (px)", Limits::range(1, 64));
  v.field("smoothing_px", smoothing_px, "depth averaged over this radius, across edges (phone LiDAR)",
          Limits::range(0, 16));
}

void ImuModel::visit(ParamVisitor& v) {
  v.field("accel_noise_std", accel_noise_std, "accelerometer noise per sample (m/s^2)", Limits::at_least(0));
  v.field("accel_bias_std", accel_bias_std, "per-sequence accelerometer bias (m/s^2)", Limits::at_least(0));
  v.field("gyro_noise_std", gyro_noise_std, "gyro noise per sample (rad/s)", Limits::at_least(0));
  v.field("gyro_bias_std", gyro_bias_std, "per-sequence gyro bias (rad/s)", Limits::at_least(0));
}

void DepthNoiseFields::visit(ParamVisitor& v) {
  std::vector<std::string> names;
  for (const auto& [name, _] : depth_noise_presets()) names.push_back(name);
  v.field("preset", preset, "a sensor's typical noise (docs/sensors.md)", Limits::one_of(names));
  v.field("sigma0", sigma0, "sigma(z) = sigma0 + sigma1 z + sigma2 z^2: constant term (m)", Limits::at_least(0));
  v.field("sigma1", sigma1, "linear term (m per m; time of flight)", Limits::at_least(0));
  v.field("sigma2", sigma2, "quadratic term (m per m^2; structured light, stereo)", Limits::at_least(0));
  v.field("baseline", baseline, "stereo or projector-camera baseline (m); with disparity_std_px gives sigma2",
          Limits::range(1e-4, 10));
  v.field("disparity_std_px", disparity_std_px, "disparity (or pattern) noise (px)", Limits::range(1e-4, 100));
  v.field("smoothing_px", smoothing_px,
          "the depth is averaged over (2 r + 1)^2 pixels, r this (px; a phone's LiDAR): neighbours' noise "
          "correlates, sigma is the averaged noise (0 = independent pixels)",
          Limits::range(0, 16));
}

bool is_rotation(const std::vector<double>& m) {
  if (m.size() != 9) return false;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double dot = 0;
      for (int k = 0; k < 3; ++k) dot += m[3 * i + k] * m[3 * j + k];
      if (std::abs(dot - (i == j ? 1.0 : 0.0)) > 1e-3) return false;
    }
  const double det = m[0] * (m[4] * m[8] - m[5] * m[7]) - m[1] * (m[3] * m[8] - m[5] * m[6]) +
                     m[2] * (m[3] * m[7] - m[4] * m[6]);
  return det > 0;
}

std::string imu_to_camera_problem(const std::vector<double>& m) {
  if (m.size() != 9) return "imu_to_camera needs 9 numbers";
  if (!is_rotation(m))
    return "imu_to_camera is not a rotation (rows must be orthonormal, determinant +1; e.g. [1, 0, 0, 0, 1, "
           "0, 0, 0, 1]): gravity would be wrong";
  return "";
}

const std::vector<std::pair<std::string, DepthNoise>>& depth_noise_presets() {
  // sigma0, sigma1, sigma2. Typical figures from the sensors' literature and
  // data sheets (docs/sensors.md); a calibrated camera should give its own.
  static const std::vector<std::pair<std::string, DepthNoise>> presets = {
      {"camboard_nano", {0.0035, 0.005, 0.0}},     // the paper: 5 mm at 30 cm, 8 mm at 90 cm
      {"pmd_flexx", {0.0025, 0.005, 0.0}},         // ToF, ~1 % of range
      {"azure_kinect", {0.0005, 0.0015, 0.0}},     // ToF NFOV: ~2 mm at 1 m
      {"kinect_v1", {0.0005, 0.0, 0.001425}},      // structured light: 1.425e-3 z^2 (Khoshelham 2012)
      {"xtion", {0.0005, 0.0, 0.001425}},          // the same PrimeSense design
      {"realsense_sr300", {0.0005, 0.0, 0.0025}},  // coded light, short range
      {"realsense_d4xx", {0.0005, 0.0, 0.0038}},   // active stereo: 0.08 px / (424 px x 50 mm)
      {"phone_lidar", {0.002, 0.008, 0.0, 0.0, 2.0}},  // phone / tablet LiDAR, upsampled and smoothed over 5x5
  };
  return presets;
}

DepthNoise read_depth_noise(const ConfigSection& at, double fx) {
  DepthNoiseFields f;
  at.read(f);
  DepthNoise n;
  for (const auto& [name, model] : depth_noise_presets())
    if (name == f.preset) n = model;
  if ((f.baseline >= 0) != (f.disparity_std_px >= 0))
    at.error(f.baseline >= 0 ? "baseline" : "disparity_std_px",
             "baseline and disparity_std_px go together (sigma2 = disparity_std_px / (fx baseline))");
  if (f.baseline >= 0 && f.disparity_std_px >= 0) {
    if (f.sigma2 >= 0) at.error("sigma2", "give sigma2 or baseline and disparity_std_px, not both");
    n.sigma2 = f.disparity_std_px / (fx * f.baseline);
  }
  if (f.sigma0 >= 0) n.sigma0 = f.sigma0;
  if (f.sigma1 >= 0) n.sigma1 = f.sigma1;
  if (f.sigma2 >= 0) n.sigma2 = f.sigma2;
  if (f.smoothing_px >= 0) n.smoothing_px = f.smoothing_px;
  if (!n.known())
    at.error("", "depth_noise gives no noise (every term 0): name a preset, or give sigma0/sigma1/sigma2 "
                 "or baseline and disparity_std_px");
  return n;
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
  require_data_file(given, path, "camera");
  ConfigFile file(path, "camera");
  const ConfigSection root = file.root();
  CameraModel cam;
  CameraFields f;
  f.name = cam.name;
  root.read(f, {"noise", "imu", "depth_noise"});
  if (auto noise = root.section("noise")) {
    noise->read(cam.noise);
    if ((cam.noise.shadow || cam.noise.disparity_step_px > 0) && !(cam.noise.baseline > 0))
      noise->error(cam.noise.shadow ? "shadow" : "disparity_step_px", "needs a baseline > 0 (m)");
  }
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
  if (auto dn = root.section("depth_noise")) {
    in.noise = read_depth_noise(*dn, in.fx);
  } else if (cam.noise.enabled) {
    in.noise = cam.noise.gaussian();  // the simulated Gaussian noise
    in.noise.sigma0 = std::max(0.0, in.noise.sigma0);
  }
  if (!(in.max_range > in.min_range))
    root.error("max_range", "max_range (" + std::to_string(in.max_range) + ") must exceed min_range (" +
                                std::to_string(in.min_range) + ")");
  cam.rate_hz = f.rate_hz;
  cam.depth_scale = f.depth_scale;
  if (!f.imu_to_camera.empty()) {
    if (const std::string why = imu_to_camera_problem(f.imu_to_camera); !why.empty()) root.error("imu_to_camera", why);
    else std::copy(f.imu_to_camera.begin(), f.imu_to_camera.end(), cam.imu.imu_to_camera.begin());
  }
  file.check();
  return cam;
}

}  // namespace graspflow::sources
