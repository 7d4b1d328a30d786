#include "perception/tracking.h"

#include <algorithm>
#include <cmath>

namespace graspflow::perception {

namespace {

double dist(const Vec3& a, const Vec3& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

/// Velocity uncertainty of a new track: a hand reaches at up to ~1 m/s.
constexpr double kNewTrackVelocityVar = 1.0;

}  // namespace

void TrackerOptions::visit(ParamVisitor& v) {
  v.field("match_radius", match_radius,
          "largest distance (m) between a track's predicted centroid and a detection of the same "
          "object",
          Limits::range(0.001, 1.0));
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
}

void AxisFilter::reset(double z, double r, double velocity_var) {
  x = z;
  v = 0;
  pxx = r;
  pxv = 0;
  pvv = velocity_var;
}

void AxisFilter::predict(double dt, double q) {
  x += v * dt;
  const double dt2 = dt * dt;
  pxx += 2 * dt * pxv + dt2 * pvv + q * dt2 * dt2 / 4;
  pxv += dt * pvv + q * dt2 * dt / 2;
  pvv += q * dt2;
}

void AxisFilter::update(double z, double r) {
  const double s = pxx + r;
  const double kx = pxx / s, kv = pxv / s;
  const double y = z - x;
  x += kx * y;
  v += kv * y;
  const double pxx0 = pxx, pxv0 = pxv;
  pxx = (1 - kx) * pxx0;
  pxv = (1 - kx) * pxv0;
  pvv -= kv * pxv0;
}

void PointFilter::reset(const Vec3& z, double r, double velocity_var) {
  for (int k = 0; k < 3; ++k) axis[k].reset(z[k], r, velocity_var);
}

void PointFilter::predict(double dt, double q) {
  for (auto& a : axis) a.predict(dt, q);
}

void PointFilter::update(const Vec3& z, double r) {
  for (int k = 0; k < 3; ++k) axis[k].update(z[k], r);
}

void PointFilter::rotate(const Vec3& w) {
  auto turn = [&](const Vec3& p) {
    return Vec3{p[0] - (w[1] * p[2] - w[2] * p[1]), p[1] - (w[2] * p[0] - w[0] * p[2]),
                p[2] - (w[0] * p[1] - w[1] * p[0])};
  };
  const Vec3 x = turn({axis[0].x, axis[1].x, axis[2].x});
  const Vec3 v = turn({axis[0].v, axis[1].v, axis[2].v});
  for (int k = 0; k < 3; ++k) axis[k].x = x[k], axis[k].v = v[k];
}

double ObjectTracker::measurement_var(const DetectedObject& o, const DepthNoise& noise) const {
  const double model = noise.at(std::max(0.0, o.centroid[2]));
  const double s = std::max(model, o_.measurement_std);
  return std::max(s * s, 1e-12);
}

Objects ObjectTracker::update(const Objects& detections, double stamp,
                              const std::optional<Vec3>& gyro, const DepthNoise& noise) {
  // Time since the last frame; a gap, or time going back, restarts tracking.
  double dt = have_stamp_ ? stamp - last_stamp_ : 0.0;
  if (have_stamp_ && (dt < 0 || dt > o_.drop_after_s)) {
    tracks_.clear();
    dt = 0;
  }
  have_stamp_ = true;
  last_stamp_ = stamp;
  const double q = o_.accel_std * o_.accel_std;
  if (dt > 0) {
    for (Track& t : tracks_) {
      if (gyro) {
        const Vec3 w{(*gyro)[0] * dt, (*gyro)[1] * dt, (*gyro)[2] * dt};
        t.centroid.rotate(w);
        for (auto& g : t.grasp) g.rotate(w);
      }
      t.centroid.predict(dt, q);
      for (auto& g : t.grasp) g.predict(dt, q);
    }
  }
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
      t.centroid.reset(m.centroid, r, kNewTrackVelocityVar);
      for (int k = 0; k < 2; ++k) t.grasp[k].reset(m.grasp[k], r, kNewTrackVelocityVar);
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
    t.centroid.update(m.centroid, r);
    t.grasp[0].update(swap ? m.grasp[1] : m.grasp[0], r);
    t.grasp[1].update(swap ? m.grasp[0] : m.grasp[1], r);
    t.last_seen = stamp;
    o.track = t.id;
    if (!o_.smooth) {
      if (swap) std::swap(o.grasp[0], o.grasp[1]);  // the track's order all the same
      continue;
    }
    o.centroid = t.centroid.position();
    o.grasp = {t.grasp[0].position(), t.grasp[1].position()};
  }
  // Tracks not seen for drop_after_s leave.
  std::erase_if(tracks_, [&](const Track& t) { return stamp - t.last_seen > o_.drop_after_s; });
  return out;
}

}  // namespace graspflow::perception
