#include "sim/scene.h"

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>

#include "io/yaml_util.h"

namespace graspflow::sources {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
using Eigen::Matrix3d;
using Eigen::Vector3d;

Vector3d vec(const YAML::Node& map, const char* key, const Vector3d& fallback,
             const std::string& file) {
  const auto v = read_vec3(map, key, {fallback.x(), fallback.y(), fallback.z()}, file);
  return {v[0], v[1], v[2]};
}

Matrix3d ypr(double yaw_deg, double pitch_deg, double roll_deg) {
  return (Eigen::AngleAxisd(yaw_deg * kDeg, Vector3d::UnitZ()) *
          Eigen::AngleAxisd(pitch_deg * kDeg, Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll_deg * kDeg, Vector3d::UnitX()))
      .toRotationMatrix();
}

// A rotation whose local z is `normal` and local x is horizontal.
Matrix3d frame_from_normal(const Vector3d& normal) {
  const Vector3d z = normal.normalized();
  Vector3d x = Vector3d::UnitZ().cross(z);
  if (x.norm() < 1e-6) x = Vector3d::UnitX();
  x.normalize();
  Matrix3d r;
  r.col(0) = x;
  r.col(1) = z.cross(x);
  r.col(2) = z;
  return r;
}

class SceneReader {
 public:
  SceneReader(Scene& scene, const std::string& file) : s_(scene), file_(file) {}

  void read(const YAML::Node& root) {
    check_keys(root, {"name", "description", "mode", "camera", "frames", "trajectory", "objects", "support"},
               file_, "scene file");
    s_.name = read_value<std::string>(root, "name", std::filesystem::path(file_).stem().string(),
                                      file_);
    s_.mode = read_value<std::string>(root, "mode", "none", file_);
    if (root["camera"]) {
      const std::filesystem::path cam = read_value<std::string>(root, "camera", "", file_);
      s_.camera = cam.is_absolute() ? cam.string()
                                    : (std::filesystem::path(file_).parent_path() / cam)
                                          .lexically_normal()
                                          .string();
    }
    s_.frames = read_value<int>(root, "frames", s_.frames, file_);
    if (s_.frames < 1) throw ConfigError(where(root["frames"], file_) + ": frames must be >= 1");
    if (const YAML::Node t = root["trajectory"]) read_trajectory(t);
    const YAML::Node objects = root["objects"];
    if (!objects || !objects.IsSequence())
      throw ConfigError(file_ + ": a scene needs an 'objects:' list");
    for (const auto& o : objects) read_object(o);
    if (const YAML::Node sup = root["support"]) {
      const auto name = read_value<std::string>(root, "support", "", file_);
      for (std::size_t i = 0; i < s_.primitives.size(); ++i)
        if (s_.primitives[i].name == name) s_.support = static_cast<int>(i);
      if (s_.support < 0) throw ConfigError(where(sup, file_) + ": no object named '" + name + "' for 'support'");
    }
  }

 private:
  void read_trajectory(const YAML::Node& t) {
    check_keys(t, {"from", "to", "look_at", "roll_deg", "roll_period_s", "pitch_deg", "tremor_mm",
                   "tremor_hz"},
               file_, "trajectory");
    Trajectory& tr = s_.trajectory;
    tr.from = vec(t, "from", tr.from, file_);
    tr.to = vec(t, "to", tr.to, file_);
    tr.look_at = vec(t, "look_at", tr.look_at, file_);
    tr.roll_deg = read_value<double>(t, "roll_deg", tr.roll_deg, file_);
    tr.roll_period_s = read_value<double>(t, "roll_period_s", tr.roll_period_s, file_);
    tr.pitch_deg = read_value<double>(t, "pitch_deg", tr.pitch_deg, file_);
    tr.tremor_mm = read_value<double>(t, "tremor_mm", tr.tremor_mm, file_);
    tr.tremor_hz = read_value<double>(t, "tremor_hz", tr.tremor_hz, file_);
  }

  int add_object(const std::string& name, const Vector3d& c, const Matrix3d& axes,
                 const Vector3d& half, const Vector3d& support, int round_axis) {
    s_.objects.push_back({name, c, axes, half, support.normalized(), round_axis});
    return static_cast<int>(s_.objects.size()) - 1;
  }

  void add(Shape shape, const Matrix3d& r, const Vector3d& c, const Vector3d& half, int object,
           bool reflective, const std::string& name) {
    s_.primitives.push_back({shape, r, c, half, object, reflective, name});
  }

  void read_object(const YAML::Node& o) {
    const std::string at = where(o, file_);
    if (!o.IsMap() || !o["type"]) throw ConfigError(at + ": an object needs a 'type'");
    const std::string type = o["type"].as<std::string>("");
    const std::string name = read_value<std::string>(o, "name", type + std::to_string(s_.primitives.size()), file_);
    const bool graspable = read_value<bool>(o, "graspable", false, file_);
    const bool reflective = read_value<bool>(o, "reflective", false, file_);
    const Vector3d pos = vec(o, "position", Vector3d::Zero(), file_);
    const Matrix3d rot = ypr(read_value<double>(o, "yaw_deg", 0, file_),
                             read_value<double>(o, "pitch_deg", 0, file_),
                             read_value<double>(o, "roll_deg", 0, file_));
    const Vector3d support = vec(o, "support_normal", Vector3d::UnitZ(), file_);
    auto positive = [&](const char* key, double fallback) {
      const double v = read_value<double>(o, key, fallback, file_);
      if (!(v > 0)) throw ConfigError(where(o[key] ? o[key] : o, file_) + ": '" + key + "' must be > 0");
      return v;
    };
    if (type == "plane") {
      const Vector3d n = vec(o, "normal", Vector3d::UnitZ(), file_);
      const auto size = read_value<std::vector<double>>(o, "size", {0, 0}, file_);
      if (size.size() != 2) throw ConfigError(at + ": plane 'size' is [width, height]");
      add(Shape::kPlane, frame_from_normal(n), pos, {size[0] / 2, size[1] / 2, 0}, -1, reflective, name);
    } else if (type == "box") {
      const Vector3d size = vec(o, "size", {0.1, 0.1, 0.1}, file_);
      if ((size.array() <= 0).any()) throw ConfigError(at + ": box sizes must be > 0");
      const int obj = graspable ? add_object(name, pos, rot, size / 2, support, -1) : -1;
      add(Shape::kBox, rot, pos, size / 2, obj, reflective, name);
    } else if (type == "cylinder") {
      const double r = positive("radius", 0.03), h = positive("height", 0.1);
      const int obj = graspable ? add_object(name, pos, rot, {r, r, h / 2}, support, 2) : -1;
      add(Shape::kCylinder, rot, pos, {r, r, h / 2}, obj, reflective, name);
    } else if (type == "sphere") {
      const double r = positive("radius", 0.03);
      const int obj = graspable ? add_object(name, pos, rot, {r, r, r}, support, 2) : -1;
      add(Shape::kSphere, rot, pos, {r, r, r}, obj, reflective, name);
    } else if (type == "table") {
      // Top surface at z = height, centred on position (x, y).
      const auto size = read_value<std::vector<double>>(o, "size", {1.2, 0.8}, file_);
      if (size.size() != 2) throw ConfigError(at + ": table 'size' is [length, width]");
      const double thick = positive("thickness", 0.03);
      const double height = read_value<double>(o, "height", 0.0, file_);
      add(Shape::kBox, rot, {pos.x(), pos.y(), height - thick / 2},
          {size[0] / 2, size[1] / 2, thick / 2}, -1, reflective, name);
    } else if (type == "door") {
      // A vertical slab; `position` is the centre of its front face, facing `normal`.
      const Vector3d n = vec(o, "normal", {0, -1, 0}, file_).normalized();
      const auto size = read_value<std::vector<double>>(o, "size", {0.9, 2.0}, file_);
      if (size.size() != 2) throw ConfigError(at + ": door 'size' is [width, height]");
      const double thick = positive("thickness", 0.04);
      const Matrix3d f = frame_from_normal(n);  // x horizontal in the door, y vertical
      add(Shape::kBox, f, pos - n * thick / 2, {size[0] / 2, size[1] / 2, thick / 2}, -1,
          reflective, name);
    } else if (type == "knob") {
      // A round knob on a stem, protruding from a door at `position` along `normal`.
      const Vector3d n = vec(o, "normal", {0, -1, 0}, file_).normalized();
      const double r = positive("radius", 0.028), stem = positive("stem_length", 0.045);
      const double stem_r = positive("stem_radius", 0.009);
      const Matrix3d f = frame_from_normal(n);
      const Vector3d centre = pos + n * (stem + r * 0.8);
      Matrix3d axes;  // round about the door normal (axis 2)
      axes.col(0) = f.col(0);
      axes.col(1) = f.col(1);
      axes.col(2) = n;
      const int obj = add_object(name, centre, axes, {r, r, r}, n, 2);
      add(Shape::kCylinder, f, pos + n * stem / 2, {stem_r, stem_r, stem / 2}, obj, reflective,
          name + "_stem");
      add(Shape::kSphere, f, centre, {r, r, r}, obj, reflective, name);
    } else if (type == "lever") {
      // A lever handle: rosette, stand-off and a horizontal bar along the door.
      const Vector3d n = vec(o, "normal", {0, -1, 0}, file_).normalized();
      const double length = positive("length", 0.12), width = positive("width", 0.022);
      const double depth = positive("depth", 0.018), offset = positive("offset", 0.055);
      const double side = read_value<double>(o, "side", 1.0, file_) >= 0 ? 1.0 : -1.0;
      const Matrix3d f = frame_from_normal(n);
      add(Shape::kCylinder, f, pos + n * 0.005, {0.025, 0.025, 0.005}, -1, reflective,
          name + "_rosette");
      add(Shape::kCylinder, f, pos + n * offset / 2, {0.008, 0.008, offset / 2}, -1, reflective,
          name + "_stem");
      const Vector3d bar = pos + n * (offset + depth / 2) + f.col(0) * side * (length / 2 - 0.01);
      const Vector3d half{length / 2, width / 2, depth / 2};
      const int obj = add_object(name, bar, f, half, n, -1);
      add(Shape::kBox, f, bar, half, obj, reflective, name);
    } else if (type == "pot") {
      // A pot standing on a counter at `position` (bottom centre), with one handle.
      const double r = positive("radius", 0.1), h = positive("height", 0.12);
      const double hl = positive("handle_length", 0.12), hw = positive("handle_width", 0.028);
      const double ht = positive("handle_thickness", 0.014);
      const double hz = read_value<double>(o, "handle_height", h * 0.85, file_);
      const Matrix3d yaw = ypr(read_value<double>(o, "handle_yaw_deg", 0, file_), 0, 0);
      add(Shape::kCylinder, Matrix3d::Identity(), pos + Vector3d(0, 0, h / 2), {r, r, h / 2}, -1,
          reflective, name + "_body");
      const Vector3d dir = yaw.col(0);
      const Vector3d c = pos + Vector3d(0, 0, hz) + dir * (r + hl / 2 - 0.005);
      const Vector3d half{hl / 2, hw / 2, ht / 2};
      const int obj = add_object(name + "_handle", c, yaw, half, Vector3d::UnitZ(), -1);
      // `reflective` is the metal body; the handle is plastic unless said otherwise.
      add(Shape::kBox, yaw, c, half, obj, read_value<bool>(o, "handle_reflective", false, file_),
          name + "_handle");
    } else if (type == "shelf") {
      // A back panel and `boards` horizontal boards; `position` is the bottom-front centre.
      const Vector3d size = vec(o, "size", {0.8, 0.3, 1.0}, file_);
      const int boards = read_value<int>(o, "boards", 3, file_);
      const double t = 0.02;
      add(Shape::kBox, rot, pos + rot * Vector3d(0, size.y(), size.z() / 2),
          {size.x() / 2, t / 2, size.z() / 2}, -1, reflective, name + "_back");
      for (int b = 0; b < boards; ++b) {
        const double z = (b + 0.5) * size.z() / boards;
        add(Shape::kBox, rot, pos + rot * Vector3d(0, size.y() / 2, z),
            {size.x() / 2, size.y() / 2, t / 2}, -1, reflective, name + "_board" + std::to_string(b));
      }
    } else if (type == "keypad") {
      // A panel on a wall with rows x cols raised keys; `position` is the panel centre.
      const Vector3d n = vec(o, "normal", {0, -1, 0}, file_).normalized();
      const int rows = read_value<int>(o, "rows", 4, file_), cols = read_value<int>(o, "cols", 3, file_);
      const double key = positive("key_size", 0.014), gap = positive("key_gap", 0.006);
      const double kd = positive("key_depth", 0.005);
      const Matrix3d f = frame_from_normal(n);
      const double pw = cols * (key + gap) + gap, ph = rows * (key + gap) + gap;
      add(Shape::kBox, f, pos + n * 0.005, {pw / 2, ph / 2, 0.005}, -1, reflective, name + "_panel");
      for (int i = 0; i < rows; ++i)
        for (int j = 0; j < cols; ++j) {
          const Vector3d c = pos + n * (0.01 + kd / 2) +
                             f.col(0) * ((j - (cols - 1) / 2.0) * (key + gap)) +
                             f.col(1) * ((i - (rows - 1) / 2.0) * (key + gap));
          add(Shape::kBox, f, c, {key / 2, key / 2, kd / 2}, -1, reflective,
              name + "_key" + std::to_string(i * cols + j));
        }
    } else {
      throw ConfigError(where(o["type"], file_) + ": unknown object type '" + type +
                        "'; types: plane, box, cylinder, sphere, table, door, knob, lever, pot, "
                        "shelf, keypad");
    }
  }

  Scene& s_;
  const std::string& file_;
};

}  // namespace

Scene load_scene(const std::string& given) {
  const std::string path = resolve_data_path(given);
  const YAML::Node root = load_yaml_file(path, "scene");
  if (!root.IsMap()) throw ConfigError(path + ": a scene file must be a mapping");
  Scene scene;
  scene.file = path;
  SceneReader(scene, path).read(root);
  return scene;
}

// ---------------------------------------------------------------- ray casting

bool intersect(const Primitive& p, const Vector3d& o, const Vector3d& d, double t_min, Hit& hit) {
  const Vector3d ol = p.rotation.transpose() * (o - p.center);
  const Vector3d dl = p.rotation.transpose() * d;
  double best = std::numeric_limits<double>::infinity();
  Vector3d normal_l = Vector3d::Zero();
  auto consider = [&](double t, const Vector3d& n) {
    if (t > t_min && t < best) {
      best = t;
      normal_l = n;
    }
  };
  switch (p.shape) {
    case Shape::kPlane: {
      if (std::abs(dl.z()) < 1e-12) return false;
      const double t = -ol.z() / dl.z();
      const Vector3d q = ol + t * dl;
      if (p.half.x() > 0 && std::abs(q.x()) > p.half.x()) return false;
      if (p.half.y() > 0 && std::abs(q.y()) > p.half.y()) return false;
      consider(t, Vector3d::UnitZ());
      break;
    }
    case Shape::kBox: {
      double t_near = -std::numeric_limits<double>::infinity();
      double t_far = std::numeric_limits<double>::infinity();
      int near_axis = 0, far_axis = 0;
      for (int a = 0; a < 3; ++a) {
        if (std::abs(dl[a]) < 1e-12) {
          if (std::abs(ol[a]) > p.half[a]) return false;
          continue;
        }
        double t0 = (-p.half[a] - ol[a]) / dl[a];
        double t1 = (p.half[a] - ol[a]) / dl[a];
        if (t0 > t1) std::swap(t0, t1);
        if (t0 > t_near) t_near = t0, near_axis = a;
        if (t1 < t_far) t_far = t1, far_axis = a;
        if (t_near > t_far) return false;
      }
      consider(t_near, Vector3d::Unit(near_axis));
      if (!(best < std::numeric_limits<double>::infinity())) consider(t_far, Vector3d::Unit(far_axis));
      break;
    }
    case Shape::kCylinder: {
      const double r = p.half.x(), h = p.half.z();
      const double a = dl.x() * dl.x() + dl.y() * dl.y();
      if (a > 1e-15) {
        const double b = ol.x() * dl.x() + ol.y() * dl.y();
        const double c = ol.x() * ol.x() + ol.y() * ol.y() - r * r;
        const double disc = b * b - a * c;
        if (disc >= 0) {
          const double sq = std::sqrt(disc);
          for (double t : {(-b - sq) / a, (-b + sq) / a}) {
            const Vector3d q = ol + t * dl;
            if (std::abs(q.z()) <= h) consider(t, Vector3d(q.x(), q.y(), 0).normalized());
          }
        }
      }
      if (std::abs(dl.z()) > 1e-12) {
        for (double zc : {-h, h}) {
          const double t = (zc - ol.z()) / dl.z();
          const Vector3d q = ol + t * dl;
          if (q.x() * q.x() + q.y() * q.y() <= r * r) consider(t, Vector3d::UnitZ());
        }
      }
      break;
    }
    case Shape::kSphere: {
      const double r = p.half.x();
      const double b = ol.dot(dl), c = ol.squaredNorm() - r * r, a = dl.squaredNorm();
      const double disc = b * b - a * c;
      if (disc < 0) return false;
      const double sq = std::sqrt(disc);
      for (double t : {(-b - sq) / a, (-b + sq) / a}) consider(t, (ol + t * dl).normalized());
      break;
    }
  }
  if (!(best < std::numeric_limits<double>::infinity())) return false;
  Vector3d n = p.rotation * normal_l;
  if (n.dot(d) > 0) n = -n;
  hit.t = best;
  hit.normal = n.normalized();
  return true;
}

double Primitive::bound() const {
  switch (shape) {
    case Shape::kPlane:
      return half.x() > 0 && half.y() > 0 ? std::hypot(half.x(), half.y())
                                          : std::numeric_limits<double>::infinity();
    case Shape::kBox: return half.norm();
    case Shape::kCylinder: return std::hypot(half.x(), half.z());
    case Shape::kSphere: return half.x();
  }
  return std::numeric_limits<double>::infinity();
}

bool cast_ray(const Scene& scene, const Vector3d& o, const Vector3d& d, Hit& hit) {
  bool any = false;
  Hit h;
  const double dd = d.squaredNorm();
  for (std::size_t i = 0; i < scene.primitives.size(); ++i) {
    const Primitive& p = scene.primitives[i];
    // Cull by the bounding sphere: skip when the ray's line misses it.
    const double r = p.bound();
    if (std::isfinite(r)) {
      const Vector3d oc = p.center - o;
      const double along = oc.dot(d);
      if (oc.squaredNorm() - along * along / dd > r * r) continue;
    }
    if (intersect(p, o, d, 1e-6, h) && (!any || h.t < hit.t)) {
      hit = h;
      hit.primitive = static_cast<int>(i);
      any = true;
    }
  }
  return any;
}

}  // namespace graspflow::sources
