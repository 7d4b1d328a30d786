// Object tracking (perception/tracking.h): association with stable ids, the
// Kalman filter's noise reduction without bias, a moving camera, the gyro.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>

#include <Eigen/Geometry>

#include "perception/tracking.h"

namespace graspflow::test {
namespace {

using perception::ObjectTracker;
using perception::TrackerOptions;

DetectedObject object_at(const Vec3& c, double half_width) {
  DetectedObject o;
  o.centroid = c;
  o.grasp = {Vec3{c[0] - half_width, c[1], c[2]}, Vec3{c[0] + half_width, c[1], c[2]}};
  return o;
}

Vec3 jitter(const Vec3& p, std::normal_distribution<double>& n, std::mt19937& rng) {
  return {p[0] + n(rng), p[1] + n(rng), p[2] + n(rng)};
}

// `truth` as a detector sees it: centroid and grasp points each with noise `n`.
DetectedObject measured(const DetectedObject& truth, std::normal_distribution<double>& n, std::mt19937& rng) {
  DetectedObject m = truth;
  m.centroid = jitter(truth.centroid, n, rng);
  m.grasp = {jitter(truth.grasp[0], n, rng), jitter(truth.grasp[1], n, rng)};
  return m;
}

double dist(const Vec3& a, const Vec3& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

struct Figures {
  double raw_jitter = 0, filtered_jitter = 0;  ///< rms frame-to-frame change of the error (m)
  double filtered_bias = 0;                    ///< |mean error| of grasp point 0 (m)
};

// An object at `start` moving at `velocity` (m/s, camera frame) seen at 30 Hz
// for `frames`, its points measured with `sigma` (m) noise; the figures over
// the frames after the first 30 (the filter's start).
Figures run(const Vec3& start, const Vec3& velocity, double sigma, int frames,
            TrackerOptions o = {}) {
  o.measurement_std = sigma;
  ObjectTracker tracker(o);
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0, sigma);
  Figures f;
  Vec3 prev_raw{}, prev_filtered{}, bias{0, 0, 0};
  int counted = 0;
  for (int i = 0; i < frames; ++i) {
    const double t = i / 30.0;
    const Vec3 c{start[0] + velocity[0] * t, start[1] + velocity[1] * t, start[2] + velocity[2] * t};
    const DetectedObject truth = object_at(c, 0.02);
    const DetectedObject m = measured(truth, n, rng);
    Objects in;
    in.objects = {m};
    const Objects out = tracker.update(in, t, std::nullopt, {});
    EXPECT_EQ(out.objects.size(), 1u);
    EXPECT_EQ(out.objects[0].track, 0) << "frame " << i;
    Vec3 raw_err{}, filt_err{};
    for (int k = 0; k < 3; ++k) {
      raw_err[k] = m.grasp[0][k] - truth.grasp[0][k];
      filt_err[k] = out.objects[0].grasp[0][k] - truth.grasp[0][k];
    }
    if (i >= 30) {
      f.raw_jitter += std::pow(dist(raw_err, prev_raw), 2);
      f.filtered_jitter += std::pow(dist(filt_err, prev_filtered), 2);
      for (int k = 0; k < 3; ++k) bias[k] += filt_err[k];
      ++counted;
    }
    prev_raw = raw_err;
    prev_filtered = filt_err;
  }
  f.raw_jitter = std::sqrt(f.raw_jitter / counted);
  f.filtered_jitter = std::sqrt(f.filtered_jitter / counted);
  f.filtered_bias = dist(Vec3{bias[0] / counted, bias[1] / counted, bias[2] / counted}, Vec3{0, 0, 0});
  return f;
}

TEST(Tracking, AStaticObjectsGraspPointsJitterAtLeastThreeTimesLessWithoutBias) {
  const Figures f = run({0, 0, 0.4}, {0, 0, 0}, 0.004, 1030, {});
  EXPECT_LT(f.filtered_jitter * 3, f.raw_jitter) << f.filtered_jitter << " vs " << f.raw_jitter;
  EXPECT_LT(f.filtered_bias, 0.001);
}

TEST(Tracking, WithoutSmoothingTheMeasurementsPassWithTheirIds) {
  TrackerOptions o;
  o.smooth = false;
  const Figures f = run({0, 0, 0.4}, {0, 0, 0}, 0.004, 100, o);
  EXPECT_DOUBLE_EQ(f.filtered_jitter, f.raw_jitter);  // run() also checks the id stays 0
}

TEST(Tracking, AnApproachAtConstantSpeedIsFollowedWithoutLag) {
  // 0.3 m/s towards the camera, from 1.2 m for 3.3 s (to 0.2 m). A filter
  // that assumed a static object would trail it by centimetres.
  const Figures f = run({0.05, 0, 1.2}, {0, 0, -0.3}, 0.002, 100, {});
  EXPECT_LT(f.filtered_bias, 0.0015) << f.filtered_jitter << " vs " << f.raw_jitter;
  EXPECT_LT(f.filtered_jitter * 2, f.raw_jitter) << f.filtered_bias;
}

TEST(Tracking, IdsStayWithTheirObjectsAndGraspPairsKeepTheirOrder) {
  ObjectTracker tracker;
  Objects a;
  a.objects = {object_at({-0.1, 0, 0.5}, 0.02), object_at({0.1, 0, 0.5}, 0.03)};
  const Objects first = tracker.update(a, 0.0, std::nullopt, {});
  ASSERT_EQ(first.objects.size(), 2u);
  const int left = first.objects[0].track, right = first.objects[1].track;
  EXPECT_NE(left, right);
  // Next frame: listed the other way round, the right one's grasp points swapped.
  Objects b;
  b.objects = {object_at({0.1, 0, 0.5}, 0.03), object_at({-0.1, 0, 0.5}, 0.02)};
  std::swap(b.objects[0].grasp[0], b.objects[0].grasp[1]);
  const Objects second = tracker.update(b, 1 / 30.0, std::nullopt, {});
  EXPECT_EQ(second.objects[0].track, right);
  EXPECT_EQ(second.objects[1].track, left);
  // The grasp points keep the track's order: point 0 stays on the side it
  // was first seen on (x = 0.07), whatever order the detection lists them in.
  EXPECT_NEAR(second.objects[0].grasp[0][0], 0.07, 1e-9);
  EXPECT_NEAR(second.objects[0].grasp[1][0], 0.13, 1e-9);
}

TEST(Tracking, ATrackUnseenForTooLongIsDroppedAndANewIdGiven) {
  TrackerOptions o;
  o.drop_after_s = 0.2;
  ObjectTracker tracker(o);
  Objects one;
  one.objects = {object_at({0, 0, 0.5}, 0.02)};
  EXPECT_EQ(tracker.update(one, 0.0, std::nullopt, {}).objects[0].track, 0);
  EXPECT_EQ(tracker.update({}, 0.1, std::nullopt, {}).objects.size(), 0u);
  EXPECT_EQ(tracker.tracks(), 1u);  // unseen 0.1 s: kept
  EXPECT_EQ(tracker.update({}, 0.25, std::nullopt, {}).objects.size(), 0u);
  EXPECT_EQ(tracker.tracks(), 0u);  // unseen 0.25 s: dropped
  EXPECT_EQ(tracker.update(one, 0.3, std::nullopt, {}).objects[0].track, 1);
}

// Unseen for exactly drop_after_s (18 frames at 60 Hz for 0.3 s) the track is
// kept, whether the stamps are k / 60 or that rounded to the nanosecond (ROS
// time, as a split graph carries them over DDS), and seen again the frame
// after it keeps its id.
TEST(Tracking, AnAgeOfExactlyTheLimitDoesNotDependOnTheStampsLastDigit) {
  // From frame 5, (5 + 18) / 60 - 5 / 60 is 0.30000000000000004 unrounded.
  for (const int first : {1, 5, 7, 8})
    for (const bool rounded : {false, true}) {
      TrackerOptions o;
      o.drop_after_s = 0.3;
      ObjectTracker tracker(o);
      Objects one;
      one.objects = {object_at({0, 0, 0.5}, 0.02)};
      auto stamp = [&](int k) {
        const double t = k / 60.0;
        return rounded ? std::round(t * 1e9) / 1e9 : t;
      };
      EXPECT_EQ(tracker.update(one, stamp(first), std::nullopt, {}).objects[0].track, 0);
      for (int k = first + 1; k <= first + 18; ++k) tracker.update({}, stamp(k), std::nullopt, {});
      EXPECT_EQ(tracker.update(one, stamp(first + 19), std::nullopt, {}).objects[0].track, 0)
          << (rounded ? "rounded stamps" : "k / 60 stamps") << " from frame " << first
          << ": unseen exactly 0.3 s is kept";
    }
}

TEST(Tracking, TheGyroPredictsATurnOfTheCamera) {
  // The camera turns at 2 rad/s about its y axis past a static object; each
  // frame the object moves ~3 cm sideways in the camera frame. With the gyro
  // the prediction follows and the association holds with a tight gate.
  TrackerOptions o;
  o.match_radius = 0.01;
  o.measurement_std = 0.002;
  auto frames_tracked = [&](bool with_gyro) {
    ObjectTracker tracker(o);
    const double w = 2.0;
    int same = 0;
    for (int i = 0; i < 15; ++i) {
      const double t = i / 30.0, a = -w * t;  // the world turns the other way in the camera
      const Vec3 c{0.5 * std::sin(a), 0, 0.5 * std::cos(a)};
      Objects in;
      in.objects = {object_at(c, 0.02)};
      const Objects out =
          tracker.update(in, t, with_gyro ? std::optional<Vec3>(Vec3{0, w, 0}) : std::nullopt, {});
      same += out.objects[0].track == 0;
    }
    return same;
  };
  EXPECT_EQ(frames_tracked(true), 15);
  EXPECT_LT(frames_tracked(false), 5);
}

TEST(Tracking, MeasurementNoiseFollowsTheCamerasModel) {
  // With the model's noise far above measurement_std, the filter trusts the
  // measurement less: the same noisy input jitters less than with a small one.
  auto filtered_step = [](const DepthNoise& noise) {
    TrackerOptions o;
    o.measurement_std = 0.0005;
    ObjectTracker tracker(o);
    Objects in;
    in.objects = {object_at({0, 0, 0.5}, 0.02)};
    for (int i = 0; i < 30; ++i) tracker.update(in, i / 30.0, std::nullopt, noise);
    in.objects[0].centroid[0] += 0.01;  // a 1 cm jump
    return tracker.update(in, 1.0, std::nullopt, noise).objects[0].centroid[0];
  };
  DepthNoise noisy;
  noisy.sigma0 = 0.01;
  EXPECT_LT(filtered_step(noisy), 0.5 * filtered_step({}));
}

// A reach that speeds up: an object on a table, the camera coming down on it
// from 0.6 m at 1.5 m/s^2 (the object moves towards the camera along the
// table's normal), its points measured with 3 mm noise at 60 Hz. The
// constant-velocity filter trails it; the constant-acceleration model, and
// the plane's change of distance (the table, measured each frame), follow it.
struct Reach {
  double bias = 0, raw_jitter = 0, jitter = 0;  ///< m, over the last 40 frames
};
// other_layer_every k > 0: every k-th frame the plane found is another one,
// parallel and 8 cm nearer (the tops of clutter around a table mostly hidden).
Reach accelerating_reach(TrackerOptions o, bool give_plane, int other_layer_every = 0) {
  o.measurement_std = 0.003;
  ObjectTracker tracker(o);
  std::mt19937 rng(3);
  std::normal_distribution<double> n(0, 0.003);
  Reach r;
  Vec3 prev_raw{}, prev{};
  double bias = 0;
  int counted = 0;
  const int frames = 60;
  for (int i = 0; i < frames; ++i) {
    const double t = i / 60.0;
    const double d = 0.6 - 0.75 * t * t;  // the camera's distance from the table
    const Vec3 c{0.02, 0.0, d - 0.05};    // the object's centre, 5 cm up; table normal (0, 0, -1)
    const DetectedObject truth = object_at(c, 0.02);
    const DetectedObject m = measured(truth, n, rng);
    Objects in;
    in.objects = {m};
    std::optional<perception::SupportPlane> plane;
    if (give_plane) plane = perception::SupportPlane{{0, 0, -1}, d, 0.012};
    if (plane && other_layer_every > 0 && i % other_layer_every == other_layer_every - 1) plane->d -= 0.08;
    const Objects out = tracker.update(in, t, std::nullopt, {}, plane);
    const double raw_err = m.grasp[0][2] - truth.grasp[0][2];
    const double err = out.objects[0].grasp[0][2] - truth.grasp[0][2];
    if (i >= frames - 40) {
      bias += err;
      r.raw_jitter += std::pow(raw_err - prev_raw[2], 2);
      r.jitter += std::pow(err - prev[2], 2);
      ++counted;
    }
    prev_raw[2] = raw_err;
    prev[2] = err;
  }
  r.bias = std::abs(bias / counted);
  r.raw_jitter = std::sqrt(r.raw_jitter / counted);
  r.jitter = std::sqrt(r.jitter / counted);
  return r;
}

TEST(Tracking, AnAcceleratingReachIsFollowedByTheAccelerationModelAndThePlane) {
  const Reach velocity = accelerating_reach({}, false);
  TrackerOptions ca;
  ca.motion = "acceleration";
  const Reach acceleration = accelerating_reach(ca, false);
  TrackerOptions pm;
  pm.plane_motion = true;
  const Reach plane = accelerating_reach(pm, true);
  const Reach plane_off = accelerating_reach({}, true);  // plane given, plane_motion off
  EXPECT_GT(velocity.bias, 0.003) << "the constant-velocity filter trails an accelerating reach";
  EXPECT_LT(acceleration.bias, velocity.bias / 3);
  EXPECT_LT(plane.bias, 0.001);
  EXPECT_LT(plane.jitter * 3, plane.raw_jitter) << plane.jitter << " vs " << plane.raw_jitter;
  EXPECT_DOUBLE_EQ(plane_off.bias, velocity.bias);
}

// A frame whose plane is another layer (or none) does not stop the plane's
// motion: the last support goes on at its rate, so the reach is still followed.
TEST(Tracking, ThePlanesMotionCoastsThroughAFrameWithAnotherPlane) {
  TrackerOptions pm;
  pm.plane_motion = true;
  const Reach every_fourth = accelerating_reach(pm, true, 4);
  const Reach velocity = accelerating_reach({}, false);
  EXPECT_LT(every_fourth.bias, 0.001) << "CV alone: " << velocity.bias;
  EXPECT_LT(every_fourth.jitter * 3, every_fourth.raw_jitter);
}

// A static object whose detection jumps 3 cm (it slides to another part of
// the object as the view cuts it): with the maneuver gate the filter takes
// the jump within a few frames, without it the filter trails it (its
// velocity has settled near zero) and then overshoots; on white noise alone
// the gate leaves the smoothing as it was.
TEST(Tracking, TheManeuverGateFollowsAJumpAndLeavesNoiseSmoothed) {
  auto run = [](double gate, double step) {
    TrackerOptions o;
    o.measurement_std = 0.003;
    o.maneuver_gate = gate;
    ObjectTracker tracker(o);
    std::mt19937 rng(5);
    std::normal_distribution<double> n(0, 0.003);
    int settle = -1;  // frames after the jump until the error stays below 6 mm
    double raw_jitter = 0, jitter = 0, prev_raw = 0, prev = 0;
    for (int i = 0; i < 120; ++i) {
      const Vec3 c{0.0, 0.0, 0.4 + (i >= 60 ? step : 0.0)};
      const DetectedObject m = measured(object_at(c, 0.02), n, rng);
      Objects in;
      in.objects = {m};
      const Objects out = tracker.update(in, i / 60.0, std::nullopt, {});
      const double err = out.objects[0].centroid[2] - c[2];
      if (i >= 20 && i < 60) {
        raw_jitter += std::pow(m.centroid[2] - c[2] - prev_raw, 2);
        jitter += std::pow(err - prev, 2);
      }
      prev_raw = m.centroid[2] - c[2];
      prev = err;
      if (i >= 60 && std::abs(err) >= 0.006) settle = i - 60 + 1;
    }
    return std::array<double, 2>{static_cast<double>(settle), std::sqrt(raw_jitter / jitter)};
  };
  const auto gated = run(11.34, 0.03), plain = run(0.0, 0.03);
  EXPECT_LE(gated[0], 4) << "frames to follow the jump";
  EXPECT_GT(plain[0], 2 * gated[0]) << "without the gate: " << plain[0];
  const auto noise_gated = run(11.34, 0.0), noise_plain = run(0.0, 0.0);
  EXPECT_GT(noise_gated[1], 3.0) << "jitter reduction on noise alone";
  EXPECT_GT(noise_gated[1], 0.8 * noise_plain[1]);
}

// Only a flat support measures the camera's motion: not an oblique plane (the
// side of a pot found as the largest "plane") nor one that bends.
TEST(Tracking, OnlyAFlatSupportIsAPlaneForTheMotion) {
  PlaneEstimate p;
  p.found = true;
  p.normal = {0, 0, -1};
  p.d = 0.5;
  p.band = 0.012;
  p.orientation = Orientation::kHorizontal;
  p.curvature = 1.0;
  const auto flat = perception::support_plane(nullptr, p, 6.5);
  ASSERT_TRUE(flat.has_value());
  EXPECT_DOUBLE_EQ(flat->d, 0.5);
  EXPECT_DOUBLE_EQ(flat->band, 0.012);
  p.orientation = Orientation::kVertical;
  EXPECT_TRUE(perception::support_plane(nullptr, p, 6.5).has_value());
  p.orientation = Orientation::kUnknown;  // no gravity: cannot tell, take it
  EXPECT_TRUE(perception::support_plane(nullptr, p, 6.5).has_value());
  p.orientation = Orientation::kOblique;
  EXPECT_FALSE(perception::support_plane(nullptr, p, 6.5).has_value());
  p.orientation = Orientation::kHorizontal;
  p.curvature = 21.0;  // the pot's side
  EXPECT_FALSE(perception::support_plane(nullptr, p, 6.5).has_value());
  p.curvature = std::nan("");
  EXPECT_FALSE(perception::support_plane(nullptr, p, 6.5).has_value());
  p.curvature = 1.0;
  p.found = false;
  EXPECT_FALSE(perception::support_plane(nullptr, p, 6.5).has_value());
}

// Intent: the hand moves at 0.3 m/s in a straight line for one of two
// objects while the camera turns to keep looking between them (no gyro).
// The target is the object whose distance shrinks fastest, not the one
// nearest the optical axis (the detector's target, index 0 here).
TEST(Tracking, TheTargetIsTheObjectTheHandClosesInOn) {
  const Eigen::Vector3d taken(0.15, 0.05, 0.0), passed(0.0, 0.0, 0.0), look(0.05, 0.03, 0.0);
  const Eigen::Vector3d start(-0.25, -0.35, 0.45);
  const Eigen::Vector3d dir = (taken - start).normalized();
  auto run = [&](double speed, double seconds, TrackerOptions o = {}) {
    ObjectTracker tracker(o);
    std::vector<int> targets;
    std::vector<double> confidences;
    const int frames = static_cast<int>(seconds * 30);
    for (int i = 0; i < frames; ++i) {
      const double t = i / 30.0;
      const Eigen::Vector3d cam = start + dir * speed * t;
      // Camera frame: z towards `look`, x horizontal.
      const Eigen::Vector3d z = (look - cam).normalized();
      const Eigen::Vector3d x = z.cross(Eigen::Vector3d::UnitZ()).normalized(), y = z.cross(x);
      auto in_camera = [&](const Eigen::Vector3d& w) {
        const Eigen::Vector3d d = w - cam;
        return Vec3{d.dot(x), d.dot(y), d.dot(z)};
      };
      Objects in;
      in.objects = {object_at(in_camera(passed), 0.03), object_at(in_camera(taken), 0.03)};
      in.target = 0;  // the detector's: nearest the axis, say
      const Objects out = tracker.update(in, t, std::nullopt, {});
      targets.push_back(out.target);
      confidences.push_back(out.target_confidence);
    }
    return std::make_pair(targets, confidences);
  };
  // 0.3 m/s for 1.5 s (45 cm of the 70): the taken object from the fourth
  // frame (three matches give a velocity), and sure of it.
  const auto [targets, confidences] = run(0.3, 1.5);
  for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(targets[k], 0) << k;
  for (std::size_t k = 6; k < targets.size(); ++k) {
    EXPECT_EQ(targets[k], 1) << k;
    EXPECT_GT(confidences[k], 0.5) << k;
    EXPECT_LE(confidences[k], 1.0) << k;
  }
  // Holding still (tremor-slow, 2 cm/s): the detector's target, no confidence.
  const auto [still, none] = run(0.02, 1.0);
  for (std::size_t k = 0; k < still.size(); ++k) {
    EXPECT_EQ(still[k], 0) << k;
    EXPECT_LT(none[k], 0) << k;
  }
}

}  // namespace
}  // namespace graspflow::test
