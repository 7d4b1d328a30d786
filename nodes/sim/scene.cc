#include "sim/scene.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>

#include "graspflow/diagnostics.h"
#include "io/data_path.h"

namespace graspflow::sources {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
using Eigen::Matrix3d;
using Eigen::Vector3d;

Vector3d v3(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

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

// The top level of a scene file.
struct SceneFields {
  std::string name, description, mode = "none", camera, support, target;
  int frames = 120;
  void visit(ParamVisitor& v) {
    v.field("name", name, "scene name (default: the file's stem)");
    v.field("description", description, "free text");
    v.field("mode", mode, "ground-truth mode of every frame",
            Limits::one_of({"tabletop", "doorknob", "pot_handle", "none"}));
    v.field("camera", camera, "camera file, relative to the scene file (default: the source's)");
    v.field("frames", frames, "frames in the sequence", Limits::range(1, 1000000));
    v.field("support", support, "name of the object whose hidden share is measured (support_hidden)");
    v.field("target", target, "name of the graded object the hand goes for (ground truth 'target')");
  }
};

// `via` stays flat (x y z of each point in turn); the reader checks and converts it.
void visit_trajectory(Trajectory& t, ParamVisitor& v, std::vector<double>& via) {
  std::array<double, 3> from{t.from.x(), t.from.y(), t.from.z()}, to{t.to.x(), t.to.y(), t.to.z()},
      look{t.look_at.x(), t.look_at.y(), t.look_at.z()};
  v.field("from", from, "camera position at the first frame (m, world z up)");
  v.field("to", to, "... at the last frame");
  v.field("look_at", look, "the point the camera looks at");
  v.field("via", via,
          "points the path passes through between from and to, x y z of each in turn (m): a smooth "
          "curve through them all; empty: a straight line");
  v.field("roll_deg", t.roll_deg, "roll oscillation amplitude about the optical axis (deg)", Limits::range(-180, 180));
  v.field("roll_period_s", t.roll_period_s, "its period (s)", Limits::at_least(1e-3));
  v.field("pitch_deg", t.pitch_deg, "constant pitch offset (deg)", Limits::range(-90, 90));
  v.field("tremor_mm", t.tremor_mm, "hand tremor amplitude (mm)", Limits::range(0, 100));
  v.field("tremor_hz", t.tremor_hz, "hand tremor frequency (Hz)", Limits::range(0, 1000));
  t.from = v3(from), t.to = v3(to), t.look_at = v3(look);
}

constexpr double kTiny = 1e-9;  // "must be > 0" as a range

// One entry of `objects:`; which keys are valid depends on its `type`.
struct ObjectFields {
  std::string type, name;
  bool graspable = false, reflective = false, handle_reflective = false;
  std::array<double, 3> position{0, 0, 0}, support_normal{0, 0, 1}, normal{0, 0, 1};
  std::vector<double> size;
  double yaw_deg = 0, pitch_deg = 0, roll_deg = 0;
  double radius = 0.03, height = 0.1, thickness = 0.03, stem_length = 0.045, stem_radius = 0.009;
  double length = 0.12, width = 0.022, depth = 0.018, offset = 0.055, side = 1.0;
  double handle_length = 0.12, handle_width = 0.028, handle_thickness = 0.014;
  double handle_height = std::nan(""), handle_yaw_deg = 0;
  int boards = 3, rows = 4, cols = 3;
  double key_size = 0.014, key_gap = 0.006, key_depth = 0.005;

  static const std::vector<std::string>& types() {
    static const std::vector<std::string> t = {"plane", "box",  "cylinder", "sphere", "table", "door",
                                               "knob",  "lever", "pot",      "shelf",  "keypad", "pull"};
    return t;
  }
  explicit ObjectFields(std::string t) : type(std::move(t)) {
    // Defaults that differ by type.
    if (type == "plane") size = {0, 0};
    if (type == "box") size = {0.1, 0.1, 0.1};
    if (type == "table") size = {1.2, 0.8}, height = 0.0;
    if (type == "door") size = {0.9, 2.0}, thickness = 0.04;
    if (type == "shelf") size = {0.8, 0.3, 1.0};
    if (type == "door" || type == "knob" || type == "lever" || type == "keypad" || type == "pull") normal = {0, -1, 0};
    if (type == "pull") length = 0.16, width = 0.012, depth = 0.005, offset = 0.002;
    if (type == "knob") radius = 0.028;
    if (type == "pot") radius = 0.1, height = 0.12;
  }
  void visit(ParamVisitor& v) {
    const Limits positive = Limits::at_least(kTiny);
    v.field("type", type, "object type", Limits::one_of(types()));
    v.field("name", name, "object name (ground truth, support)");
    v.field("graspable", graspable,
            "graded by the ground truth (boxes, cylinders, spheres; the others are listed as ungraded things)");
    v.field("reflective", reflective, "saturates the ToF sensor with some probability");
    v.field("position", position, "position (m, world; meaning per type)");
    v.field("yaw_deg", yaw_deg, "rotation about world z (deg)");
    v.field("pitch_deg", pitch_deg, "rotation about y (deg)");
    v.field("roll_deg", roll_deg, "rotation about x (deg)");
    v.field("support_normal", support_normal, "normal of the plane it stands on");
    const bool has_normal =
        type == "plane" || type == "door" || type == "knob" || type == "lever" || type == "keypad" || type == "pull";
    if (has_normal) v.field("normal", normal, "the face's normal (world)");
    if (type == "plane" || type == "box" || type == "table" || type == "door" || type == "shelf")
      v.field("size", size, "sizes (m): plane/door [width, height], table [length, width], box/shelf [x, y, z]",
              Limits::at_least(0));
    if (type == "cylinder" || type == "sphere" || type == "knob" || type == "pot")
      v.field("radius", radius, "radius (m)", positive);
    if (type == "cylinder" || type == "pot") v.field("height", height, "height (m)", positive);
    if (type == "table") v.field("height", height, "height of the top surface (m)");
    if (type == "table" || type == "door") v.field("thickness", thickness, "thickness (m)", positive);
    if (type == "knob") {
      v.field("stem_length", stem_length, "stem length (m)", positive);
      v.field("stem_radius", stem_radius, "stem radius (m)", positive);
    }
    if (type == "lever") {
      v.field("length", length, "bar length (m)", positive);
      v.field("width", width, "bar width (m)", positive);
      v.field("depth", depth, "bar depth (m)", positive);
      v.field("offset", offset, "stand-off from the door (m)", positive);
      v.field("side", side, "bar points right (>= 0) or left (< 0)");
    }
    if (type == "pull") {
      v.field("length", length, "bar length (m)", positive);
      v.field("width", width, "bar width (m)", positive);
      v.field("depth", depth, "bar thickness (m)", positive);
      v.field("offset", offset, "gap between the door and the bar, bridged by its two feet (m)", positive);
    }
    if (type == "pot") {
      v.field("handle_length", handle_length, "handle length (m)", positive);
      v.field("handle_width", handle_width, "handle width (m)", positive);
      v.field("handle_thickness", handle_thickness, "handle thickness (m)", positive);
      v.field("handle_height", handle_height, "handle height above the bottom (m; default 0.85 height)");
      v.field("handle_yaw_deg", handle_yaw_deg, "handle direction about world z (deg)");
      v.field("handle_reflective", handle_reflective, "the handle saturates too (it is plastic unless said)");
    }
    if (type == "shelf") v.field("boards", boards, "horizontal boards", Limits::range(0, 100));
    if (type == "keypad") {
      v.field("rows", rows, "key rows", Limits::range(1, 100));
      v.field("cols", cols, "key columns", Limits::range(1, 100));
      v.field("key_size", key_size, "key size (m)", positive);
      v.field("key_gap", key_gap, "gap between keys (m)", positive);
      v.field("key_depth", key_depth, "how far keys stand proud (m)", positive);
    }
  }
};

class SceneReader {
 public:
  SceneReader(Scene& scene, const ConfigSection& root) : s_(scene), root_(root) {}

  void read() {
    SceneFields f;
    f.name = std::filesystem::path(root_.file()).stem().string();
    root_.read(f, {"trajectory", "objects"});
    s_.name = f.name;
    s_.mode = f.mode;
    s_.frames = f.frames;
    if (!f.camera.empty()) {
      const std::filesystem::path cam = f.camera;
      s_.camera = cam.is_absolute() ? cam.string()
                                    : (std::filesystem::path(root_.file()).parent_path() / cam)
                                          .lexically_normal()
                                          .string();
    }
    if (auto t = root_.section("trajectory")) {
      std::vector<double> via;
      t->read_fields([&](ParamVisitor& v) { visit_trajectory(s_.trajectory, v, via); });
      if (via.size() % 3 != 0)
        t->error("via", fmt::format("{} numbers: x y z of each point in turn (a multiple of 3)", via.size()));
      for (std::size_t k = 0; k + 2 < via.size(); k += 3)
        s_.trajectory.via.emplace_back(via[k], via[k + 1], via[k + 2]);
    }
    if (!root_.has("objects")) root_.error("", "a scene needs an 'objects:' list");
    for (const ConfigSection& o : root_.list("objects")) read_object(o);
    if (!f.support.empty()) {
      for (std::size_t i = 0; i < s_.primitives.size(); ++i)
        if (s_.primitives[i].name == f.support) s_.support = static_cast<int>(i);
      if (s_.support < 0) root_.error("support", "no object named '" + f.support + "' for 'support'");
    }
    if (!f.target.empty()) {
      const bool graded = std::any_of(s_.objects.begin(), s_.objects.end(),
                                      [&](const SceneObject& o) { return o.graded && o.name == f.target; });
      if (!graded) root_.error("target", "no graded object named '" + f.target + "' for 'target'");
      s_.target = f.target;
    }
  }

 private:
  int add_object(const std::string& name, const Vector3d& c, const Matrix3d& axes,
                 const Vector3d& half, const Vector3d& support, int round_axis, bool graded = true) {
    s_.objects.push_back({name, c, axes, half, support.normalized(), round_axis, graded});
    return static_cast<int>(s_.objects.size()) - 1;
  }

  void add(Shape shape, const Matrix3d& r, const Vector3d& c, const Vector3d& half, int object,
           bool reflective, const std::string& name) {
    s_.primitives.push_back({shape, r, c, half, object, reflective, name});
  }

  bool sizes(const ConfigSection& o, const ObjectFields& f, std::size_t n, const char* what) {
    if (f.size.size() == n && std::all_of(f.size.begin(), f.size.end(), [&](double x) { return n == 2 || x > 0; }))
      return true;
    o.error("size", f.type + " 'size' is " + what);
    return false;
  }

  void read_object(const ConfigSection& o) {
    if (!o.has("type")) {
      o.error("", "an object needs a 'type' (" + join(ObjectFields::types()) + ")");
      return;
    }
    ObjectFields f(o.text("type"));
    const auto& types = ObjectFields::types();
    if (std::find(types.begin(), types.end(), f.type) == types.end()) {
      std::string msg = "unknown object type '" + f.type + "'";
      const std::string guess = did_you_mean(f.type, types);
      if (!guess.empty()) msg += " (did you mean '" + guess + "'?)";
      o.error("type", msg + "; types: " + join(types));
      return;
    }
    f.name = f.type + std::to_string(s_.primitives.size());
    o.read_fields([&](ParamVisitor& v) { f.visit(v); });
    const std::string& name = f.name;
    const bool reflective = f.reflective;
    const Vector3d pos = v3(f.position);
    const Matrix3d rot = ypr(f.yaw_deg, f.pitch_deg, f.roll_deg);
    const Vector3d support = v3(f.support_normal);
    const std::string& type = f.type;
    if (type == "plane") {
      if (!sizes(o, f, 2, "[width, height]")) return;
      add(Shape::kPlane, frame_from_normal(v3(f.normal)), pos, {f.size[0] / 2, f.size[1] / 2, 0}, -1,
          reflective, name);
    } else if (type == "box") {
      if (!sizes(o, f, 3, "[x, y, z], each > 0")) return;
      const Vector3d size(f.size[0], f.size[1], f.size[2]);
      const int obj = add_object(name, pos, rot, size / 2, support, -1, f.graspable);
      add(Shape::kBox, rot, pos, size / 2, obj, reflective, name);
    } else if (type == "cylinder") {
      const double r = f.radius, h = f.height;
      const int obj = add_object(name, pos, rot, {r, r, h / 2}, support, 2, f.graspable);
      add(Shape::kCylinder, rot, pos, {r, r, h / 2}, obj, reflective, name);
    } else if (type == "sphere") {
      const double r = f.radius;
      const int obj = add_object(name, pos, rot, {r, r, r}, support, 2, f.graspable);
      add(Shape::kSphere, rot, pos, {r, r, r}, obj, reflective, name);
    } else if (type == "table") {
      // Top surface at z = height, centred on position (x, y).
      if (!sizes(o, f, 2, "[length, width]")) return;
      const double thick = f.thickness;
      add(Shape::kBox, rot, {pos.x(), pos.y(), f.height - thick / 2},
          {f.size[0] / 2, f.size[1] / 2, thick / 2}, -1, reflective, name);
    } else if (type == "door") {
      // A vertical slab; `position` is the centre of its front face, facing `normal`.
      if (!sizes(o, f, 2, "[width, height]")) return;
      const Vector3d n = v3(f.normal).normalized();
      const double thick = f.thickness;
      const Matrix3d fr = frame_from_normal(n);  // x horizontal in the door, y vertical
      add(Shape::kBox, fr, pos - n * thick / 2, {f.size[0] / 2, f.size[1] / 2, thick / 2}, -1,
          reflective, name);
    } else if (type == "knob") {
      // A round knob on a stem, protruding from a door at `position` along `normal`.
      const Vector3d n = v3(f.normal).normalized();
      const double r = f.radius, stem = f.stem_length, stem_r = f.stem_radius;
      const Matrix3d fr = frame_from_normal(n);
      const Vector3d centre = pos + n * (stem + r * 0.8);
      Matrix3d axes;  // round about the door normal (axis 2)
      axes.col(0) = fr.col(0);
      axes.col(1) = fr.col(1);
      axes.col(2) = n;
      const int obj = add_object(name, centre, axes, {r, r, r}, n, 2);
      add(Shape::kCylinder, fr, pos + n * stem / 2, {stem_r, stem_r, stem / 2}, obj, reflective,
          name + "_stem");
      add(Shape::kSphere, fr, centre, {r, r, r}, obj, reflective, name);
    } else if (type == "lever") {
      // A lever handle: rosette, stand-off and a horizontal bar along the door.
      const Vector3d n = v3(f.normal).normalized();
      const double length = f.length, width = f.width, depth = f.depth, offset = f.offset;
      const double side = f.side >= 0 ? 1.0 : -1.0;
      const Matrix3d fr = frame_from_normal(n);
      // The rosette is a real thing the truth does not grade (a detection on
      // it is not debris); the bar is the graded handle.
      const int rosette = add_object(name + "_rosette", pos + n * 0.005, fr, {0.025, 0.025, 0.005}, n, 2, false);
      add(Shape::kCylinder, fr, pos + n * 0.005, {0.025, 0.025, 0.005}, rosette, reflective,
          name + "_rosette");
      add(Shape::kCylinder, fr, pos + n * offset / 2, {0.008, 0.008, offset / 2}, -1, reflective,
          name + "_stem");
      const Vector3d bar = pos + n * (offset + depth / 2) + fr.col(0) * side * (length / 2 - 0.01);
      const Vector3d half{length / 2, width / 2, depth / 2};
      const int obj = add_object(name, bar, fr, half, n, -1);
      add(Shape::kBox, fr, bar, half, obj, reflective, name);
    } else if (type == "pot") {
      // A pot standing on a counter at `position` (bottom centre), with one handle.
      const double r = f.radius, h = f.height;
      const double hl = f.handle_length, hw = f.handle_width, ht = f.handle_thickness;
      const double hz = std::isnan(f.handle_height) ? h * 0.85 : f.handle_height;
      const Matrix3d yaw = ypr(f.handle_yaw_deg, 0, 0);
      add(Shape::kCylinder, Matrix3d::Identity(), pos + Vector3d(0, 0, h / 2), {r, r, h / 2}, -1,
          reflective, name + "_body");
      const Vector3d dir = yaw.col(0);
      const Vector3d c = pos + Vector3d(0, 0, hz) + dir * (r + hl / 2 - 0.005);
      const Vector3d half{hl / 2, hw / 2, ht / 2};
      const int obj = add_object(name + "_handle", c, yaw, half, Vector3d::UnitZ(), -1);
      // `reflective` is the metal body; the handle is plastic unless said otherwise.
      add(Shape::kBox, yaw, c, half, obj, f.handle_reflective, name + "_handle");
    } else if (type == "shelf") {
      // A back panel and `boards` horizontal boards; `position` is the bottom-front centre.
      if (!sizes(o, f, 3, "[x, y, z], each > 0")) return;
      const Vector3d size(f.size[0], f.size[1], f.size[2]);
      const int boards = f.boards;
      const double t = 0.02;
      add(Shape::kBox, rot, pos + rot * Vector3d(0, size.y(), size.z() / 2),
          {size.x() / 2, t / 2, size.z() / 2}, -1, reflective, name + "_back");
      for (int b = 0; b < boards; ++b) {
        const double z = (b + 0.5) * size.z() / boards;
        add(Shape::kBox, rot, pos + rot * Vector3d(0, size.y() / 2, z),
            {size.x() / 2, size.y() / 2, t / 2}, -1, reflective, name + "_board" + std::to_string(b));
      }
    } else if (type == "pull") {
      // A cabinet's bar handle, nearly flush: a horizontal bar `offset` off the
      // door on two feet, its front offset + depth proud; `position` is its
      // centre on the door's face.
      const Vector3d n = v3(f.normal).normalized();
      const double length = f.length, width = f.width, depth = f.depth, offset = f.offset;
      const Matrix3d fr = frame_from_normal(n);
      for (const double end : {-1.0, 1.0})
        add(Shape::kBox, fr, pos + n * offset / 2 + fr.col(0) * end * (length / 2 - width / 2),
            {width / 2, width / 2, offset / 2}, -1, reflective, name + "_foot");
      const Vector3d bar = pos + n * (offset + depth / 2);
      const Vector3d half{length / 2, width / 2, depth / 2};
      const int obj = add_object(name, bar, fr, half, n, -1);
      add(Shape::kBox, fr, bar, half, obj, reflective, name);
    } else if (type == "keypad") {
      // A panel on a wall with rows x cols raised keys; `position` is the panel centre.
      const Vector3d n = v3(f.normal).normalized();
      const int rows = f.rows, cols = f.cols;
      const double key = f.key_size, gap = f.key_gap, kd = f.key_depth;
      const Matrix3d fr = frame_from_normal(n);
      const double pw = cols * (key + gap) + gap, ph = rows * (key + gap) + gap;
      add(Shape::kBox, fr, pos + n * 0.005, {pw / 2, ph / 2, 0.005}, -1, reflective, name + "_panel");
      for (int i = 0; i < rows; ++i)
        for (int j = 0; j < cols; ++j) {
          const Vector3d c = pos + n * (0.01 + kd / 2) +
                             fr.col(0) * ((j - (cols - 1) / 2.0) * (key + gap)) +
                             fr.col(1) * ((i - (rows - 1) / 2.0) * (key + gap));
          const std::string key_name = name + "_key" + std::to_string(i * cols + j);
          const int obj = add_object(key_name, c, fr, {key / 2, key / 2, kd / 2}, n, -1, false);
          add(Shape::kBox, fr, c, {key / 2, key / 2, kd / 2}, obj, reflective, key_name);
        }
    }
  }

  Scene& s_;
  const ConfigSection& root_;
};

}  // namespace

Scene load_scene(const std::string& given) {
  const std::string path = resolve_data_path(given);
  require_data_file(given, path, "scene");
  ConfigFile file(path, "scene");
  Scene scene;
  scene.file = path;
  if (file.ok()) {
    const ConfigSection root = file.root();
    SceneReader(scene, root).read();
  }
  file.check();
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
