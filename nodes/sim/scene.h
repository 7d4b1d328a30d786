// Simulated scenes (configs/scenes/*.yaml): primitives (plane, box, cylinder,
// sphere) and composites (table, door, knob, lever, pot, shelf, keypad),
// graspable objects with their support, and the camera trajectory.
// World frame: metres, z up, gravity along -z.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace graspflow::sources {

enum class Shape { kPlane, kBox, kCylinder, kSphere };

struct Primitive {
  Shape shape = Shape::kBox;
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< local -> world
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  /// box: half sizes; cylinder: (radius, radius, half height) about local z;
  /// sphere: (r, r, r); plane: local z is the normal, (half x, half y, 0), 0 = unbounded.
  Eigen::Vector3d half = Eigen::Vector3d::Zero();
  int object = -1;          ///< index into Scene::objects, -1 = none (a support, a wall)
  bool reflective = false;  ///< saturates the ToF sensor with some probability
  std::string name;
  /// Radius of a sphere about `center` that holds the primitive (ray culling).
  double bound() const;
};

/// A separate rigid thing: its true geometry, for ground truth. Graded
/// objects (`graspable: true`, knobs, levers, handles) are what recall and
/// grasp errors are scored on; the others (clutter, trays, keys) are real
/// things a detection may rightly be on.
struct SceneObject {
  std::string name;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();  ///< columns: object axes (world)
  Eigen::Vector3d half_extents = Eigen::Vector3d::Zero();
  Eigen::Vector3d support_normal = Eigen::Vector3d::UnitZ();  ///< normal of its supporting plane
  int round_axis = -1;  ///< axis index it is round about (cylinder, sphere: 2), -1 = none
  bool graded = true;
};

struct Trajectory {
  Eigen::Vector3d from{0, -0.6, 0.6};
  Eigen::Vector3d to{0, -0.25, 0.3};
  Eigen::Vector3d look_at{0, 0, 0};
  /// Points the path passes through between `from` and `to`, in order (a
  /// smooth curve through all of them: a hand that heads for one object and
  /// veers to another). Empty: a straight line.
  std::vector<Eigen::Vector3d> via;
  double roll_deg = 0.0;        ///< roll oscillation amplitude about the optical axis
  double roll_period_s = 3.0;
  double pitch_deg = 0.0;       ///< constant pitch offset (looking above/below the target)
  double tremor_mm = 1.5;       ///< hand tremor amplitude
  double tremor_hz = 8.0;
};

struct Scene {
  std::string name;
  std::string file;
  std::string mode = "none";   ///< ground-truth mode of the scene
  std::string camera;          ///< camera file (resolved path), may be empty
  int frames = 120;
  Trajectory trajectory;
  std::vector<Primitive> primitives;
  std::vector<SceneObject> objects;
  int support = -1;  ///< primitive whose hidden share the ground truth reports, -1 = none
  std::string target;  ///< graded object the hand goes for ("" = not said)
};

/// Loads a scene file; throws ConfigError naming file:line.
Scene load_scene(const std::string& path);

// ---------------------------------------------------------------- ray casting

struct Hit {
  double t = 0.0;                          ///< ray parameter (distance for unit rays)
  int primitive = -1;
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  ///< unit, facing the ray
};

/// Nearest intersection of the ray o + t d (t > t_min) with one primitive.
bool intersect(const Primitive& p, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_min,
               Hit& hit);

/// Nearest intersection with any primitive of the scene.
bool cast_ray(const Scene& scene, const Eigen::Vector3d& o, const Eigen::Vector3d& d, Hit& hit);

}  // namespace graspflow::sources
