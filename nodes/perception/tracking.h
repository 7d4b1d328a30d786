// Object tracking across frames: each detection is associated with a track
// (nearest predicted centroid within a gate), and the track's centroid and
// two grasp points are filtered with a constant-velocity Kalman filter per
// axis. The measurement noise comes from the camera's depth noise model at the
// object's depth (or a fixed value without one); the process noise is the
// relative acceleration between hand and object a reach can have. Between
// frames the camera's rotation (the gyroscope, when there is one) moves every
// tracked point, so a turn of the wrist is predicted rather than filtered
// away. A track not seen for `drop_after_s` is dropped.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "graspflow/params.h"
#include "messages/messages.h"

namespace graspflow::perception {

struct TrackerOptions {
  /// Largest distance (m) between a track's predicted centroid and a
  /// detection for them to be the same object.
  double match_radius = 0.05;
  /// Motion model of each tracked point: "velocity" (constant velocity,
  /// white acceleration `accel_std`) or "acceleration" (constant
  /// acceleration, white jerk `jerk_std`: follows a reach that speeds up and
  /// slows down without trailing it).
  std::string motion = "velocity";
  /// Relative acceleration of hand and object (m/s^2, std): how quickly a
  /// reach can change speed. Larger follows faster and smooths less.
  double accel_std = 0.5;
  /// With motion "acceleration": how quickly the acceleration changes (m/s^3, std).
  double jerk_std = 2.0;
  /// Std (m) of one measured grasp point when the camera has no depth noise
  /// model; with one, the model's noise at the object's depth (larger of
  /// the two when both are given and this is not 0).
  double measurement_std = 0.004;
  /// A track not matched for this long (s) is dropped.
  double drop_after_s = 0.3;
  /// Output the filtered centroid and grasp points; false: the measured ones
  /// (tracks and ids only).
  bool smooth = true;
  /// Intent: the target is the tracked object the hand closes in on fastest
  /// (its distance from the camera shrinking), when that is at least this
  /// fast (m/s); slower (holding still, tremor) it is the detector's (nearest
  /// the optical axis).
  double approach_speed = 0.05;
  /// The current target stays unless another closes this much faster (a
  /// share of its closing speed): no flicker between two objects side by side.
  double switch_margin = 0.1;
  /// Tracks matched at least this many frames give velocities and may be
  /// targets (a new track's velocity is not known yet).
  std::int64_t min_updates = 3;
  /// The support plane measures the camera's motion along its normal: what
  /// the branch grasps is fixed to it (on the table, on the door, on the
  /// counter's pot), and the plane's distance from the camera changes only
  /// by translation (a turn leaves it alone). Its change between frames moves
  /// every track before the filter predicts, so an approach that speeds up
  /// or slows down is followed, not trailed. False: the filter alone.
  bool plane_motion = false;
  /// plane_motion: a plane that bends more than this (1/m: the gate's
  /// max_curvature, 6.5; a pot's side measures 7-20) is not a support.
  double plane_max_curvature = 6.5;
  /// Maneuver detection: when a measured point's normalized innovation
  /// squared (over its 3 axes) exceeds this, its filter's covariance is
  /// scaled by NIS/3 before the update (fading memory), so that the filter
  /// follows a change its motion model did not foresee: a reach's turn, a
  /// detection that slides as the object leaves the view. 11.34: the 99 %
  /// point of chi-squared with 3 degrees of freedom (1 in 100 frames of a
  /// well-modelled track). 0: never.
  double maneuver_gate = 11.34;
  void visit(ParamVisitor& v);
};

/// The support plane of a frame as the tracker uses it (camera frame: n.x + d = 0).
struct SupportPlane {
  Vec3 normal{0, 0, -1};
  double d = 0;
  double band = 0;  ///< its inlier distance (m): how far a fit may move by noise
};

/// The support a branch's objects are fixed to, from the frame's plane, for
/// TrackerOptions::plane_motion: none when the plane was not found, is oblique
/// to gravity (no table, door or counter: the side of a pot, a slope of
/// clutter) or bends more than max_curvature. Its pose is refitted robustly
/// over the cloud (robust_plane_pose) when the cloud is given: the motion is
/// read from its change between frames, which the plain fit's wander (0.3 deg
/// median, 1.2 deg p90 on a crowded table) would put into every track; not
/// a support inferred from bases (PlaneEstimate::from_bases), which has no
/// points of its own.
std::optional<SupportPlane> support_plane(const PointCloud* cloud, const PlaneEstimate& plane, double max_curvature);

/// Kalman filter of one coordinate: position, velocity and (with
/// `accelerates`) acceleration; without it the acceleration stays 0.
struct AxisFilter {
  Eigen::Vector3d s = Eigen::Vector3d::Zero();  ///< position, velocity, acceleration
  Eigen::Matrix3d p = Eigen::Matrix3d::Zero();  ///< covariance
  bool accelerates = false;
  void reset(double z, double r, double velocity_var, double accel_var);  ///< accel_var 0: no acceleration state
  /// q: the white acceleration's variance (constant velocity) or the white
  /// jerk's (constant acceleration).
  void predict(double dt, double q);
  void update(double z, double r);     ///< r: measurement variance
  double x() const { return s[0]; }
  double v() const { return s[1]; }
};

/// A filtered point (x, y, z).
struct PointFilter {
  std::array<AxisFilter, 3> axis;
  void reset(const Vec3& z, double r, double velocity_var, double accel_var);
  void predict(double dt, double q);
  /// gate > 0: a measurement whose NIS exceeds it first scales the
  /// covariance by NIS/3 (TrackerOptions::maneuver_gate).
  void update(const Vec3& z, double r, double gate = 0.0);
  /// Moves the point (and its velocity and acceleration) by a small camera
  /// rotation `w_dt` (rad, camera frame): p' = p - w_dt x p.
  void rotate(const Vec3& w_dt);
  /// Moves the point by a measured displacement (m), its velocity unchanged.
  void move(const Vec3& by);
  Vec3 position() const { return {axis[0].x(), axis[1].x(), axis[2].x()}; }
};

class ObjectTracker {
 public:
  explicit ObjectTracker(TrackerOptions o = {}) : o_(o) {}

  /// One frame's detections at `stamp` (s); `gyro`: the camera's angular
  /// velocity (rad/s, camera frame) when known; `noise`: the camera's depth
  /// noise model; `plane`: the support the objects are fixed to, when known
  /// (TrackerOptions::plane_motion). Returns the detections with their track
  /// ids and filtered centroid and grasp points, in the detections' order.
  Objects update(const Objects& detections, double stamp, const std::optional<Vec3>& gyro,
                 const DepthNoise& noise, const std::optional<SupportPlane>& plane = std::nullopt);

  std::size_t tracks() const { return tracks_.size(); }
  const TrackerOptions& options() const { return o_; }

 private:
  struct Track {
    int id = 0;
    PointFilter centroid;
    std::array<PointFilter, 2> grasp;
    double last_seen = 0;
    std::int64_t updates = 0;  ///< frames matched
    Vec3 plane_rate{0, 0, 0};  ///< the centroid's velocity the plane measured (m/s), beside the filter's
  };
  /// Sets out.target (and its confidence) from the hand's approach, when it moves.
  void approach_target(Objects& out, const std::vector<int>& track_of);
  /// Whether this frame's plane is the last frame's, so that its change
  /// measures the camera's motion (false: no plane now or then, or another one).
  bool same_plane(const std::optional<SupportPlane>& plane, double dt) const;
  double measurement_var(const DetectedObject& o, const DepthNoise& noise) const;

  TrackerOptions o_;
  std::vector<Track> tracks_;
  int next_id_ = 0;
  int target_id_ = -1;  ///< track id of the last approach target
  std::optional<SupportPlane> last_plane_;
  std::optional<double> plane_rate_;  ///< d/dt of the plane's distance, while the same plane is seen (m/s)
  double plane_seen_ = 0;             ///< stamp of the last frame whose own plane was the support
  bool have_stamp_ = false;
  double last_stamp_ = 0;
};

}  // namespace graspflow::perception
