#include "io/tum_sequence.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "io/camera_model.h"
#include "io/png16.h"
#include "io/data_path.h"

namespace graspflow::sources {

namespace fs = std::filesystem;

namespace {

std::string at_line(const std::string& file, int line) { return file + ":" + std::to_string(line); }

bool finite3(const Vec3& v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }

// camera.yaml of a sequence (docs/formats.md §1): every key optional, defaults from
// the reader's parameters (the TUM Kinect values).
struct SequenceCamera {
  std::string name;
  CameraIntrinsics c;
  double depth_scale = 5000;
  double rate_hz = 30;
  std::vector<double> imu_to_camera;
  void visit(ParamVisitor& v) {
    v.field("name", name, "camera name");
    v.field("width", c.width, "image width (px)", Limits::range(1, 8192));
    v.field("height", c.height, "image height (px)", Limits::range(1, 8192));
    v.field("fx", c.fx, "focal length (px)", Limits::range(1e-3, 1e6));
    v.field("fy", c.fy, "focal length (px)", Limits::range(1e-3, 1e6));
    v.field("cx", c.cx, "principal point (px)", Limits::range(-1e5, 1e5));
    v.field("cy", c.cy, "principal point (px)", Limits::range(-1e5, 1e5));
    v.field("min_range", c.min_range, "nearest valid depth (m)", Limits::range(0, 100));
    v.field("max_range", c.max_range, "farthest valid depth (m)", Limits::range(0, 100));
    v.field("depth_scale", depth_scale, "PNG value per metre", Limits::range(1e-3, 1e9));
    v.field("rate_hz", rate_hz, "frame rate (Hz)", Limits::range(1e-3, 10000));
    v.field("imu_to_camera", imu_to_camera, "3x3 rotation, row-major (9 numbers)", Limits::range(-1, 1));
  }
};

}  // namespace

SequenceCameraFile read_sequence_camera(const std::string& path, const CameraIntrinsics& fallback,
                                        double fallback_depth_scale) {
  ConfigFile file(path, "camera.yaml");
  const ConfigSection root = file.root();
  SequenceCamera f;
  f.c = fallback;
  f.depth_scale = fallback_depth_scale;
  root.read(f, {"depth_noise"});
  // The image size and focal lengths must come from the camera: a default
  // (Kinect-class 640x480, fx 525) would silently change every result.
  for (const char* key : {"width", "height", "fx", "fy"})
    if (!root.has(key))
      root.error("", std::string("camera.yaml has no '") + key +
                         "': give the camera's width, height, fx and fy (cx, cy default to the image centre)");
  if (!root.has("cx")) f.c.cx = 0.5 * (f.c.width - 1);
  if (!root.has("cy")) f.c.cy = 0.5 * (f.c.height - 1);
  file.check();
  if (auto dn = root.section("depth_noise")) f.c.noise = sources::read_depth_noise(*dn, f.c.fx);
  if (!(f.c.max_range > f.c.min_range)) root.error("max_range", "max_range must exceed min_range");
  if (!f.imu_to_camera.empty())
    if (const std::string why = imu_to_camera_problem(f.imu_to_camera); !why.empty()) root.error("imu_to_camera", why);
  file.check();
  SequenceCameraFile out;
  out.camera = f.c;
  out.depth_scale = f.depth_scale;
  // The depth comes rounded to its unit: part of the noise the thresholds
  // derived from the model must allow for.
  out.camera.noise.quantum = 1.0 / f.depth_scale;
  out.rate_hz = f.rate_hz;
  if (!f.imu_to_camera.empty()) {
    out.imu_to_camera.emplace();
    std::copy(f.imu_to_camera.begin(), f.imu_to_camera.end(), out.imu_to_camera->begin());
  }
  return out;
}

namespace {

void read_camera_yaml(const std::string& path, TumSequence& seq) {
  const SequenceCameraFile f = read_sequence_camera(path, seq.camera, seq.depth_scale);
  seq.camera = f.camera;
  seq.depth_scale = f.depth_scale;
  if (f.imu_to_camera) seq.imu_to_camera = *f.imu_to_camera;
  seq.has_camera_file = true;
}

// Splits a data line into fields; returns false for comments and blank lines.
bool fields_of(const std::string& raw, std::vector<std::string>& out) {
  out.clear();
  std::string line = raw;
  if (!line.empty() && line.back() == '\r') line.pop_back();
  const auto first = line.find_first_not_of(" \t");
  if (first == std::string::npos || line[first] == '#') return false;
  std::istringstream in(line);
  std::string f;
  while (in >> f) out.push_back(f);
  return true;
}

double number(const std::string& text, const std::string& where_text) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    throw ConfigError(where_text + ": '" + text + "' is not a number");
  }
  if (used != text.size()) throw ConfigError(where_text + ": '" + text + "' is not a number");
  if (!std::isfinite(v)) throw ConfigError(where_text + ": value '" + text + "' is not finite");
  return v;
}

Vec3 vec3_json(const nlohmann::json& j, const std::string& where_text) {
  if (!j.is_array() || j.size() != 3) throw ConfigError(where_text + ": expected [x, y, z]");
  Vec3 v{};
  for (int i = 0; i < 3; ++i) {
    if (!j[i].is_number()) throw ConfigError(where_text + ": expected numbers in [x, y, z]");
    v[i] = j[i].get<double>();
  }
  if (!finite3(v)) throw ConfigError(where_text + ": non-finite coordinate");
  return v;
}

}  // namespace

bool is_tum_folder(const std::string& path) {
  std::error_code ec;
  return fs::is_directory(path, ec) && fs::exists(fs::path(path) / "depth.txt", ec);
}

namespace {

// "timestamp x y z" lines (`columns` names them for the error), increasing, finite.
std::vector<TumImuEntry> read_tum_vectors(const std::string& path, const std::string& columns) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open");
  std::vector<TumImuEntry> out;
  std::string line;
  std::vector<std::string> f;
  for (int n = 1; std::getline(in, line); ++n) {
    if (!fields_of(line, f)) continue;
    if (f.size() != 4) throw ConfigError(at_line(path, n) + ": expected '" + columns + "'");
    TumImuEntry e;
    e.stamp = number(f[0], at_line(path, n));
    for (int i = 0; i < 3; ++i) e.value[i] = number(f[i + 1], at_line(path, n));
    if (!out.empty() && e.stamp <= out.back().stamp)
      throw ConfigError(at_line(path, n) + ": timestamp out of order or duplicated");
    out.push_back(e);
  }
  return out;
}

// The entry nearest to `stamp` within max_gap.
const TumImuEntry* nearest(const std::vector<TumImuEntry>& v, double stamp, double max_gap) {
  auto it = std::lower_bound(v.begin(), v.end(), stamp, [](const TumImuEntry& e, double s) { return e.stamp < s; });
  const TumImuEntry* best = nullptr;
  if (it != v.end()) best = &*it;
  if (it != v.begin() && (best == nullptr || std::abs((it - 1)->stamp - stamp) < std::abs(best->stamp - stamp)))
    best = &*(it - 1);
  if (best == nullptr || std::abs(best->stamp - stamp) > max_gap) return nullptr;
  return best;
}

}  // namespace

std::vector<TumImuEntry> read_tum_accel(const std::string& path) {
  return read_tum_vectors(path, "timestamp ax ay az");
}

std::vector<TumImuEntry> read_tum_gyro(const std::string& path) {
  return read_tum_vectors(path, "timestamp wx wy wz");
}

TumSequence open_tum(const std::string& dir, const CameraIntrinsics& fallback,
                     double fallback_depth_scale) {
  TumSequence seq;
  seq.dir = dir;
  seq.camera = fallback;
  seq.depth_scale = fallback_depth_scale;
  if (!fs::is_directory(dir)) throw ConfigError(dir + ": not a folder");
  const std::string cam = (fs::path(dir) / "camera.yaml").string();
  if (fs::exists(cam)) {
    read_camera_yaml(cam, seq);
  } else {
    spdlog::warn("{}: no camera.yaml; assuming {}x{} with fx {} fy {} cx {} cy {} (tum_source parameters). "
                 "Write the camera's width, height, fx, fy, cx, cy (and depth_scale) into camera.yaml",
                 dir, fallback.width, fallback.height, fallback.fx, fallback.fy, fallback.cx, fallback.cy);
    seq.camera.noise.quantum = 1.0 / seq.depth_scale;  // as read_sequence_camera does with one
  }

  // depth.txt: "timestamp depth/NAME.png", strictly increasing timestamps.
  const std::string depth_txt = (fs::path(dir) / "depth.txt").string();
  std::ifstream depth(depth_txt);
  if (!depth) throw ConfigError(depth_txt + ": cannot open (is this a TUM-layout folder?)");
  std::string line;
  std::vector<std::string> f;
  for (int n = 1; std::getline(depth, line); ++n) {
    if (!fields_of(line, f)) continue;
    if (f.size() != 2)
      throw ConfigError(at_line(depth_txt, n) + ": expected 'timestamp depth/NAME.png'");
    const double stamp = number(f[0], at_line(depth_txt, n));
    if (!seq.depth.empty() && stamp <= seq.depth.back().stamp)
      throw ConfigError(at_line(depth_txt, n) + ": timestamp " + f[0] +
                        (stamp == seq.depth.back().stamp ? " is duplicated" : " is out of order") +
                        " (previous: line " + std::to_string(seq.depth.back().line) + ")");
    seq.depth.push_back({stamp, f[1], n});
  }
  if (seq.depth.empty()) throw ConfigError(depth_txt + ": no frames listed");

  const std::string accel_txt = (fs::path(dir) / "accelerometer.txt").string();
  if (fs::exists(accel_txt)) seq.accel = read_tum_accel(accel_txt);
  const std::string gyro_txt = (fs::path(dir) / "gyroscope.txt").string();
  if (fs::exists(gyro_txt)) seq.gyro = read_tum_gyro(gyro_txt);

  // groundtruth.jsonl: one line per depth frame.
  const std::string gt = (fs::path(dir) / "groundtruth.jsonl").string();
  if (fs::exists(gt)) {
    seq.truth = read_truth_lines(gt);
    if (seq.truth.size() != seq.depth.size())
      throw ConfigError(gt + ": " + std::to_string(seq.truth.size()) + " lines for " +
                        std::to_string(seq.depth.size()) + " depth frames");
  }
  return seq;
}

DepthFrame read_tum_depth(const TumSequence& seq, std::size_t i) {
  const TumDepthEntry& e = seq.depth.at(i);
  const std::string path = (fs::path(seq.dir) / e.png).string();
  if (!fs::exists(path))
    throw std::runtime_error(path + ": missing (listed at depth.txt:" + std::to_string(e.line) + ")");
  const Gray16Image img = read_png16(path);
  if (img.width != seq.camera.width || img.height != seq.camera.height)
    throw std::runtime_error(fmt::format("{}: image is {}x{} but the camera is {}x{}{}", path,
                                         img.width, img.height, seq.camera.width,
                                         seq.camera.height,
                                         seq.has_camera_file ? " (camera.yaml)" : " (parameters)"));
  DepthFrame frame;
  frame.camera = seq.camera;
  frame.origin = path;
  frame.depth.resize(img.pixels.size());
  frame.flags.resize(img.pixels.size());
  const float inv = static_cast<float>(1.0 / seq.depth_scale);
  for (std::size_t k = 0; k < img.pixels.size(); ++k) {
    frame.depth[k] = static_cast<float>(img.pixels[k]) * inv;
    frame.flags[k] = img.pixels[k] == 0 ? kPixelNoReturn : kPixelValid;
  }
  return frame;
}

std::optional<ImuSample> tum_imu_at(const TumSequence& seq, double stamp, double max_gap) {
  const TumImuEntry* best = nearest(seq.accel, stamp, max_gap);
  if (best == nullptr) return std::nullopt;
  ImuSample s;
  s.stamp = best->stamp;
  s.accel = best->value;
  s.imu_to_camera = seq.imu_to_camera;
  if (const TumImuEntry* w = nearest(seq.gyro, stamp, max_gap)) {
    s.gyro = w->value;
    s.has_gyro = true;
  }
  return s;
}

std::string format_truth_line(std::uint64_t frame, double stamp, const GroundTruth& truth) {
  nlohmann::ordered_json j;
  j["frame"] = frame;
  j["stamp"] = stamp;
  j["mode"] = truth.mode;
  j["objects"] = nlohmann::ordered_json::array();
  for (const auto& o : truth.objects) {
    nlohmann::ordered_json obj;
    obj["centroid"] = o.centroid;
    obj["grasp"] = {o.grasp[0], o.grasp[1]};
    obj["name"] = o.name;
    obj["visible_pixels"] = o.visible_pixels;
    j["objects"].push_back(obj);
  }
  if (!truth.others.empty()) {
    j["others"] = nlohmann::ordered_json::array();
    for (const auto& o : truth.others) {
      nlohmann::ordered_json obj;
      obj["name"] = o.name;
      obj["center"] = o.center;
      obj["axes"] = {o.axes[0], o.axes[1], o.axes[2]};
      obj["half"] = o.half;
      j["others"].push_back(obj);
    }
  }
  if (truth.support_hidden >= 0) j["support_hidden"] = truth.support_hidden;
  if (!truth.target.empty()) j["target"] = truth.target;
  return j.dump();
}

std::vector<GroundTruth> read_truth_lines(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot be read");
  std::vector<GroundTruth> out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.empty()) continue;
    out.push_back(parse_truth_line(line, at_line(path, n)));
  }
  return out;
}

GroundTruth parse_truth_line(const std::string& line, const std::string& where_text) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(line);
  } catch (const nlohmann::json::exception& e) {
    throw ConfigError(where_text + ": not valid JSON: " + e.what());
  }
  GroundTruth gt;
  if (!j.contains("mode") || !j["mode"].is_string())
    throw ConfigError(where_text + ": missing 'mode'");
  gt.mode = j["mode"].get<std::string>();
  if (j.contains("objects")) {
    for (const auto& o : j["objects"]) {
      GroundTruthObject obj;
      if (!o.contains("centroid") || !o.contains("grasp") || !o["grasp"].is_array() ||
          o["grasp"].size() != 2)
        throw ConfigError(where_text + ": an object needs 'centroid' and two 'grasp' points");
      obj.centroid = vec3_json(o["centroid"], where_text);
      obj.grasp = {vec3_json(o["grasp"][0], where_text), vec3_json(o["grasp"][1], where_text)};
      if (o.contains("name") && o["name"].is_string()) obj.name = o["name"].get<std::string>();
      if (o.contains("visible_pixels") && o["visible_pixels"].is_number_integer())
        obj.visible_pixels = o["visible_pixels"].get<int>();
      gt.objects.push_back(obj);
    }
  }
  if (j.contains("others")) {
    if (!j["others"].is_array()) throw ConfigError(where_text + ": 'others' is not a list");
    for (const auto& o : j["others"]) {
      if (!o.is_object() || !o.contains("center") || !o.contains("axes") || !o.contains("half") ||
          !o["axes"].is_array() || o["axes"].size() != 3)
        throw ConfigError(where_text + ": an entry of 'others' needs 'center', three 'axes' and 'half'");
      GroundTruthOther other;
      other.center = vec3_json(o["center"], where_text);
      for (int a = 0; a < 3; ++a) other.axes[a] = vec3_json(o["axes"][a], where_text);
      other.half = vec3_json(o["half"], where_text);
      for (double h : other.half)
        if (!(h >= 0)) throw ConfigError(where_text + ": 'half' of an entry of 'others' must be >= 0");
      if (o.contains("name") && o["name"].is_string()) other.name = o["name"].get<std::string>();
      gt.others.push_back(other);
    }
  }
  if (j.contains("support_hidden") && j["support_hidden"].is_number())
    gt.support_hidden = j["support_hidden"].get<double>();
  if (j.contains("target")) {
    if (!j["target"].is_string()) throw ConfigError(where_text + ": 'target' must be an object's name");
    gt.target = j["target"].get<std::string>();
  }
  return gt;
}

std::string write_tum_depth(const std::string& dir, std::uint64_t index, double stamp,
                            const DepthFrame& frame, double depth_scale) {
  const std::string name = fmt::format("depth/{:06d}.png", index);
  Gray16Image img;
  img.width = frame.camera.width;
  img.height = frame.camera.height;
  img.pixels.resize(frame.depth.size());
  for (std::size_t k = 0; k < frame.depth.size(); ++k) {
    const double q = std::round(static_cast<double>(frame.depth[k]) * depth_scale);
    const bool valid = std::isfinite(frame.depth[k]) && frame.depth[k] > 0 &&
                       (frame.flags.empty() || frame.flags[k] == kPixelValid);
    img.pixels[k] = valid ? static_cast<std::uint16_t>(std::clamp(q, 1.0, 65535.0)) : 0;
  }
  write_png16((fs::path(dir) / name).string(), img);
  return fmt::format("{:.6f} {}", stamp, name);
}

std::string format_tum_camera(const CameraIntrinsics& c, double depth_scale, const Mat3& r,
                              double rate_hz) {
  return fmt::format(
      "width: {}\nheight: {}\nfx: {}\nfy: {}\ncx: {}\ncy: {}\ndepth_scale: {}\n"
      "min_range: {}\nmax_range: {}\nrate_hz: {}\nimu_to_camera: [{}, {}, {}, {}, {}, {}, {}, {}, {}]\n",
      c.width, c.height, c.fx, c.fy, c.cx, c.cy, depth_scale, c.min_range, c.max_range, rate_hz,
      r[0], r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[8]) +
         (c.noise.known()
              ? fmt::format("depth_noise: {{sigma0: {}, sigma1: {}, sigma2: {}{}}}\n", c.noise.sigma0, c.noise.sigma1,
                            c.noise.sigma2,
                            c.noise.smoothing_px > 0 ? fmt::format(", smoothing_px: {}", c.noise.smoothing_px)
                                                     : std::string())
              : std::string());
}

}  // namespace graspflow::sources
