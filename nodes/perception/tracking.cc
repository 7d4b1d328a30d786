#include "perception/tracking.h"

#include <algorithm>
#include <cmath>

#include "perception/ransac.h"

namespace graspflow::perception {

namespace {

double dist(const Vec3& a, const Vec3& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

/// A vector in the camera frame after the camera turned by the small rotation
/// `w` (rad): p' = p - w x p.
Vec3 turned_by(const Vec3& p, const Vec3& w) {
  return {p[0] - (w[1] * p[2] - w[2] * p[1]), p[1] - (w[2] * p[0] - w[0] * p[2]), p[2] - (w[0] * p[1] - w[1] * p[0])};
}

/// Velocity uncertainty of a new track: a hand reaches at up to ~1 m/s.
constexpr double kNewTrackVelocityVar = 1.0;
/// Acceleration uncertainty of a new track (motion "acceleration"): a reach
/// speeds up at up to ~2 m/s^2.
constexpr double kNewTrackAccelVar = 4.0;

}  // namespace

void TrackerOptions::visit(ParamVisitor& v) {
  v.field("match_radius", match_radius,
          "largest distance (m) between a track's predicted centroid and a detection of the same "
          "object",
          Limits::range(0.001, 1.0));
  v.field("motion", motion,
          "motion model of a tracked point: velocity (constant, white acceleration accel_std) or "
          "acceleration (constant, white jerk jerk_std: follows a reach that speeds up and slows "
          "down)",
          Limits::one_of({"velocity", "acceleration"}));
  v.field("jerk_std", jerk_std, "motion acceleration: how quickly the acceleration changes (m/s^3, std)",
          Limits::range(0.001, 1000.0));
  v.field("accel_std", accel_std,
          "relative acceleration of hand and object (m/s^2, std): larger follows faster, smooths "
          "less",
          Limits::range(0.001, 100.0));
  v.field("measurement_std", measurement_std,
          "std (m) of a measured grasp point without a camera noise model; with one, the larger "
          "of this and the model's noise at the object's depth (0: the model alone)",
          Limits::range(0.0, 1.0));
  v.field("drop_after_s", drop_after_s, "a track not matched for this long (s) is dropped",
          Limits::range(0.0, 3600.0));
  v.field("smooth", smooth,
          "output the filtered centroid and grasp points (false: the measured ones, with track ids)");
  v.field("approach_speed", approach_speed,
          "intent: the target is the object the hand closes in on fastest when that is at least this "
          "fast (m/s); slower, the detector's (nearest the optical axis)",
          Limits::range(0.0, 100.0));
  v.field("switch_margin", switch_margin,
          "intent: another object takes over only when it closes this much faster (share of the "
          "current target's closing speed)",
          Limits::range(0.0, 10.0));
  v.field("plane_motion", plane_motion,
          "the support plane's change of distance between frames moves every track before the "
          "filter predicts (what the branch grasps is fixed to the plane): an approach that speeds up "
          "is followed, not trailed");
  v.field("plane_max_curvature", plane_max_curvature,
          "plane_motion: a plane that bends more than this (1/m) is not a support (a pot's side)",
          Limits::range(0.0, 1000.0));
  v.field("maneuver_gate", maneuver_gate,
          "a measured point this improbable under the filter (normalized innovation squared over its 3 "
          "axes above this; 11.34: 1 in 100) scales the filter's covariance by NIS/3 before the update, "
          "which then follows it (0: never)",
          Limits::range(0.0, 1000.0));
  v.field("min_updates", min_updates, "intent: tracks matched this many frames give velocities and may be targets",
          Limits::range(1, 1000));
}

std::optional<SupportPlane> support_plane(const PointCloud* cloud, const PlaneEstimate& plane, double max_curvature) {
  if (!plane.found || plane.orientation == Orientation::kOblique || plane.orientation == Orientation::kNone ||
      !(plane.curvature <= max_curvature))
    return std::nullopt;
  SupportPlane s{plane.normal, plane.d, plane.band};
  // A support inferred from the bases of what stands on it has no points of
  // its own to refit (its mask also holds the wall's): its pose is as found.
  if (cloud != nullptr && !plane.from_bases)
    if (const auto pose = robust_plane_pose(*cloud, plane)) {
      s.normal = pose->normal;
      s.d = pose->d;
    }
  return s;
}

void AxisFilter::reset(double z, double r, double velocity_var, double accel_var) {
  accelerates = accel_var > 0;
  s = {z, 0, 0};
  p = Eigen::Vector3d(r, velocity_var, accel_var).asDiagonal();
}

void AxisFilter::predict(double dt, double q) {
  // x' = x + v dt + a dt^2/2, v' = v + a dt; the white noise (acceleration,
  // or jerk) enters through g.
  Eigen::Matrix3d f = Eigen::Matrix3d::Identity();
  f(0, 1) = dt;
  Eigen::Vector3d g(dt * dt / 2, dt, 0);
  if (accelerates) {
    f(0, 2) = dt * dt / 2;
    f(1, 2) = dt;
    g = {dt * dt * dt / 6, dt * dt / 2, dt};
  }
  s = f * s;
  p = f * p * f.transpose() + q * g * g.transpose();
}

void AxisFilter::update(double z, double r) {
  const double innovation_var = p(0, 0) + r;
  const Eigen::Vector3d k = p.col(0) / innovation_var;
  s += k * (z - s[0]);
  p -= k * p.row(0);
  p = (p + p.transpose()) / 2;  // keep it symmetric against rounding
}

void PointFilter::reset(const Vec3& z, double r, double velocity_var, double accel_var) {
  for (int k = 0; k < 3; ++k) axis[k].reset(z[k], r, velocity_var, accel_var);
}

void PointFilter::predict(double dt, double q) {
  for (auto& a : axis) a.predict(dt, q);
}

void PointFilter::update(const Vec3& z, double r, double gate) {
  // A maneuver: the measurement is improbable under the filter's own
  // uncertainty (the object moved unlike the model, or its detection jumped
  // from one part of it to another); fading memory: the covariance grows so
  // the filter follows rather than trails or overshoots.
  if (gate > 0) {
    double nis = 0;
    for (int k = 0; k < 3; ++k) {
      const double v = z[k] - axis[k].x();
      nis += v * v / (axis[k].p(0, 0) + r);
    }
    if (nis > gate)
      for (auto& a : axis) a.p *= nis / 3.0;
  }
  for (int k = 0; k < 3; ++k) axis[k].update(z[k], r);
}

void PointFilter::move(const Vec3& by) {
  for (int k = 0; k < 3; ++k) axis[k].s[0] += by[k];
}

void PointFilter::rotate(const Vec3& w) {
  for (int d = 0; d < 3; ++d) {
    const Vec3 turned = turned_by({axis[0].s[d], axis[1].s[d], axis[2].s[d]}, w);
    for (int k = 0; k < 3; ++k) axis[k].s[d] = turned[k];
  }
}

double ObjectTracker::measurement_var(const DetectedObject& o, const DepthNoise& noise) const {
  const double model = noise.at(std::max(0.0, o.centroid[2]));
  const double s = std::max(model, o_.measurement_std);
  return std::max(s * s, 1e-12);
}

// Stamps are exact to a microsecond at best (TUM files; ROS time is
// nanoseconds, a float of seconds rounds): an age of exactly drop_after_s
// (18 frames at 60 Hz for 0.3 s) must not flip with the last digit of how
// the stamp was carried.
constexpr double kStampResolution = 1e-6;

bool ObjectTracker::same_plane(const std::optional<SupportPlane>& plane, double dt) const {
  if (!o_.plane_motion || !plane || !last_plane_ || dt <= 0) return false;
  const Vec3& n = plane->normal;
  const Vec3& m = last_plane_->normal;
  // The same plane: its normal turned by less than a wrist turns in a frame
  // (10 deg), and its distance went on changing at the rate it did (within
  // half its inlier band: another plane parallel to it lies at least a band
  // away, or RANSAC would have taken both as one), or, with no rate yet, by
  // less than a hand moves at 2 m/s. Otherwise another plane was found (the
  // floor, a tray, a book) and its distance says nothing about the motion.
  constexpr double kMaxTurnCos = 0.98481;  // cos 10 deg
  constexpr double kMaxHandSpeed = 2.0;    // m/s
  const double cos_turn = n[0] * m[0] + n[1] * m[1] + n[2] * m[2];
  const double dd = plane->d - last_plane_->d;
  if (cos_turn < kMaxTurnCos) return false;
  if (plane_rate_) return std::abs(dd - *plane_rate_ * dt) <= std::max(plane->band, last_plane_->band) / 2;
  return std::abs(dd) <= kMaxHandSpeed * dt;
}

Objects ObjectTracker::update(const Objects& detections, double stamp, const std::optional<Vec3>& gyro,
                              const DepthNoise& noise, const std::optional<SupportPlane>& plane) {
  // Time since the last frame; a gap, or time going back, restarts tracking.
  double dt = have_stamp_ ? stamp - last_stamp_ : 0.0;
  if (have_stamp_ && (dt < 0 || dt > o_.drop_after_s + kStampResolution)) {
    tracks_.clear();
    last_plane_.reset();
    dt = 0;
  }
  // The support this frame: the plane found, when it is the last one moved
  // on; else, for up to drop_after_s since the last one, the last one moved on
  // at its rate (turned by the gyroscope): a frame whose plane is another
  // layer (a crowd of box tops parallel to a table 80 % hidden, found one
  // frame in four) or none does not stop the motion, nor restart its rate.
  std::optional<SupportPlane> support = plane;
  bool plane_moved = same_plane(plane, dt);
  if (plane_moved) {
    plane_rate_ = (plane->d - last_plane_->d) / dt;
    plane_seen_ = stamp;
  } else if (o_.plane_motion && last_plane_ && plane_rate_ && dt > 0 &&
             stamp - plane_seen_ <= o_.drop_after_s + kStampResolution) {
    SupportPlane coast = *last_plane_;
    if (gyro) coast.normal = turned_by(coast.normal, {(*gyro)[0] * dt, (*gyro)[1] * dt, (*gyro)[2] * dt});
    coast.d += *plane_rate_ * dt;
    support = coast;
    plane_moved = true;
  } else {
    if (!plane || !last_plane_ || dt > 0) plane_rate_.reset();
    plane_seen_ = stamp;
  }
  // A point fixed to the plane keeps its height above it: measured in the
  // last frame (before the turn), restored along the plane's normal now.
  // Taken at each point, where the two fits agree best (near the objects,
  // the inliers), rather than from the distance at the camera, which a
  // small tilt of a fit moves by its lever arm.
  auto height_before = [&](const PointFilter& f) {
    const Vec3 q = f.position();
    const Vec3& m = last_plane_->normal;
    return m[0] * q[0] + m[1] * q[1] + m[2] * q[2] + last_plane_->d;
  };
  auto restore_height = [&](PointFilter& f, double h) {
    const Vec3 q = f.position();
    const Vec3& n = support->normal;
    const double u = h - (n[0] * q[0] + n[1] * q[1] + n[2] * q[2] + support->d);
    const Vec3 by{u * n[0], u * n[1], u * n[2]};
    f.move(by);
    return by;
  };
  have_stamp_ = true;
  last_stamp_ = stamp;
  const bool accelerates = o_.motion == "acceleration";
  const double q = accelerates ? o_.jerk_std * o_.jerk_std : o_.accel_std * o_.accel_std;
  const double accel_var = accelerates ? kNewTrackAccelVar : 0.0;
  if (dt > 0) {
    for (Track& t : tracks_) {
      double hc = 0;
      std::array<double, 2> hg{};
      if (plane_moved) {
        hc = height_before(t.centroid);
        for (int k = 0; k < 2; ++k) hg[k] = height_before(t.grasp[k]);
      }
      if (gyro) {
        const Vec3 w{(*gyro)[0] * dt, (*gyro)[1] * dt, (*gyro)[2] * dt};
        t.centroid.rotate(w);
        for (auto& g : t.grasp) g.rotate(w);
      }
      t.plane_rate = {0, 0, 0};
      if (plane_moved) {
        const Vec3 by = restore_height(t.centroid, hc);
        for (int k = 0; k < 2; ++k) restore_height(t.grasp[k], hg[k]);
        t.plane_rate = {by[0] / dt, by[1] / dt, by[2] / dt};
      }
      t.centroid.predict(dt, q);
      for (auto& g : t.grasp) g.predict(dt, q);
    }
  }
  last_plane_ = support;
  // Nearest pairs first, one to one, within the gate.
  struct Pair {
    double d;
    std::size_t track, detection;
  };
  std::vector<Pair> pairs;
  for (std::size_t t = 0; t < tracks_.size(); ++t)
    for (std::size_t e = 0; e < detections.objects.size(); ++e)
      if (const double d = dist(tracks_[t].centroid.position(), detections.objects[e].centroid);
          d <= o_.match_radius)
        pairs.push_back({d, t, e});
  std::stable_sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) { return a.d < b.d; });
  std::vector<int> track_of(detections.objects.size(), -1);
  std::vector<char> used(tracks_.size(), 0);
  for (const Pair& p : pairs) {
    if (used[p.track] || track_of[p.detection] >= 0) continue;
    used[p.track] = 1;
    track_of[p.detection] = static_cast<int>(p.track);
  }
  Objects out = detections;
  for (std::size_t e = 0; e < detections.objects.size(); ++e) {
    const DetectedObject& m = detections.objects[e];
    DetectedObject& o = out.objects[e];
    const double r = measurement_var(m, noise);
    if (track_of[e] < 0) {
      Track t;
      t.id = next_id_++;
      t.centroid.reset(m.centroid, r, kNewTrackVelocityVar, accel_var);
      for (int k = 0; k < 2; ++k) t.grasp[k].reset(m.grasp[k], r, kNewTrackVelocityVar, accel_var);
      t.last_seen = stamp;
      o.track = t.id;
      tracks_.push_back(std::move(t));
      continue;
    }
    Track& t = tracks_[static_cast<std::size_t>(track_of[e])];
    // The two grasp points carry no order of their own: pair them with the
    // track's the way that moves them least.
    const Vec3 p0 = t.grasp[0].position(), p1 = t.grasp[1].position();
    const bool swap = dist(m.grasp[0], p1) + dist(m.grasp[1], p0) <
                      dist(m.grasp[0], p0) + dist(m.grasp[1], p1);
    t.centroid.update(m.centroid, r, o_.maneuver_gate);
    t.grasp[0].update(swap ? m.grasp[1] : m.grasp[0], r, o_.maneuver_gate);
    t.grasp[1].update(swap ? m.grasp[0] : m.grasp[1], r, o_.maneuver_gate);
    t.last_seen = stamp;
    ++t.updates;
    o.track = t.id;
    if (!o_.smooth) {
      if (swap) std::swap(o.grasp[0], o.grasp[1]);  // the track's order all the same
      continue;
    }
    o.centroid = t.centroid.position();
    o.grasp = {t.grasp[0].position(), t.grasp[1].position()};
  }
  approach_target(out, track_of);
  // Tracks not seen for drop_after_s leave.
  std::erase_if(tracks_, [&](const Track& t) { return stamp - t.last_seen > o_.drop_after_s + kStampResolution; });
  return out;
}

void ObjectTracker::approach_target(Objects& out, const std::vector<int>& track_of) {
  // The object the hand goes for is the one it closes in on: for a hand
  // moving at speed s, an object at angle a off its line of motion comes
  // nearer at s cos(a). The rate is that of the object's distance from the
  // camera, |p|' = p . p' / |p| from its track's filtered position and
  // velocity: a turn of the camera moves p at right angles to p and leaves
  // it alone, so no gyroscope is needed and the camera may look elsewhere.
  std::optional<std::size_t> best, current;
  std::vector<double> closing(out.objects.size(), 0.0);  // 0: not an established track
  for (std::size_t e = 0; e < out.objects.size(); ++e) {
    if (track_of[e] < 0) continue;
    const Track& t = tracks_[static_cast<std::size_t>(track_of[e])];
    if (t.updates < o_.min_updates) continue;
    const Vec3 p = t.centroid.position();
    const double r = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    if (r <= 0) continue;
    double dot = 0;
    // Its velocity relative to the camera: the filter's (what the plane did
    // not explain) and the plane's.
    for (int a = 0; a < 3; ++a) dot += p[a] * (t.centroid.axis[a].v() + t.plane_rate[a]);
    closing[e] = -dot / r;
    if (out.objects[e].track == target_id_) current = e;
    if (!best || closing[e] > closing[*best]) best = e;
  }
  if (!best || closing[*best] < o_.approach_speed) return;
  std::size_t pick = *best;
  if (current && current != best && closing[*current] >= o_.approach_speed &&
      closing[*best] <= closing[*current] * (1.0 + o_.switch_margin))
    pick = *current;
  // How sure: its share of the closing speed of the two fastest.
  double runner_up = 0.0;
  for (std::size_t e = 0; e < closing.size(); ++e)
    if (e != pick) runner_up = std::max(runner_up, closing[e]);
  out.target = static_cast<int>(pick);
  out.target_confidence = closing[pick] / (closing[pick] + runner_up);
  target_id_ = out.objects[pick].track;
}

}  // namespace graspflow::perception
