// The paper's pipeline: each function on synthetic clouds with known answers,
// graph-level regression per mode on recorded sequences, the real frames, and
// degenerate input (all-invalid frames, empty clouds, NaNs).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "support/temp_path.h"
#include "eval/evaluation.h"
#include "perception/perception.h"
#include "builtin/paper_modes.h"
#include "builtin/overlay_sink.h"
#include "sim/record.h"
#include "sim/simulator.h"
#include "io/tum_sequence.h"
#include "support/graph_harness.h"

namespace graspflow::test {
namespace {

using namespace graspflow::perception;
using Eigen::Vector3d;
// cloud_from_depth without a range crop (CloudOptions defaults to the
// camera's max_range).
const CloudOptions kNoCrop{0.0, 1e9, 1};
namespace fs = std::filesystem;

const std::string kConfigs = GRASPFLOW_SOURCE_DIR "/configs";
const std::string kPaper = GRASPFLOW_SOURCE_DIR "/graphs/paper.yaml";

// A depth frame of a plane n.p + d = 0 seen by a 160x120 camera, with noise.
DepthFrame plane_frame(const Vector3d& n, double d, double noise, std::uint64_t seed,
                       double outlier_fraction = 0.0) {
  DepthFrame f;
  f.camera = {160, 120, 80.0, 80.0, 79.5, 59.5, 0.05, 5.0, {}};
  f.depth.assign(160 * 120, 0.0f);
  f.flags.assign(160 * 120, kPixelValid);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, noise);
  std::uniform_real_distribution<double> u01(0, 1);
  for (int v = 0; v < 120; ++v)
    for (int u = 0; u < 160; ++u) {
      const Vector3d ray((u - 79.5) / 80.0, (v - 59.5) / 80.0, 1.0);
      const double z = -d / n.dot(ray);
      double zz = z + g(rng);
      if (u01(rng) < outlier_fraction) zz = 0.2 + 0.5 * u01(rng);
      f.depth[v * 160 + u] = static_cast<float>(zz);
    }
  return f;
}

using eval::dist;
using eval::grasp_error;

double median(std::vector<double> v) {
  if (v.empty()) return 1e9;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return v[v.size() / 2];
}

double angle_deg(const Vec3& a, const Vector3d& b) {
  const Vector3d v(a[0], a[1], a[2]);
  return std::acos(std::clamp(std::abs(v.normalized().dot(b.normalized())), 0.0, 1.0)) * 180 / M_PI;
}

TEST(CloudFromDepth, BackProjectsAndDropsInvalidPixels) {
  DepthFrame f = plane_frame(Vector3d(0, 0, -1), 0.5, 0.0, 1);  // z = 0.5 everywhere
  f.depth[0] = 0.0f;
  f.depth[1] = std::nanf("");
  f.flags[2] = kPixelFlying;
  const PointCloud c = cloud_from_depth(f, kNoCrop);
  EXPECT_EQ(c.valid.size(), 160u * 120 - 3);
  EXPECT_FALSE(c.is_valid(0));
  EXPECT_FALSE(c.is_valid(1));
  EXPECT_FALSE(c.is_valid(2));
  const auto& p = c.points[60 * 160 + 100];
  EXPECT_NEAR(p[0], (100 - 79.5) / 80.0 * 0.5, 1e-6);
  EXPECT_NEAR(p[1], (60 - 59.5) / 80.0 * 0.5, 1e-6);
  EXPECT_NEAR(p[2], 0.5, 1e-6);
  const PointCloud s = cloud_from_depth(f, {0.0, 0.4, 2});  // crop removes everything
  EXPECT_EQ(s.width, 80);
  EXPECT_TRUE(s.valid.empty());
}

// max_range 0 takes the camera's own range: a camera that reads to 0.45 m
// keeps nothing of a plane at 0.5 m, one that reads to 4 m keeps it all, and
// the cloud's max_depth says where the cut was (the pot-handle rule tells a
// handle from a surface running out of range by it).
TEST(CloudFromDepth, MaxRangeZeroIsTheCamerasOwn) {
  DepthFrame f = plane_frame(Vector3d(0, 0, -1), 0.5, 0.0, 1);
  CloudOptions o;
  ASSERT_EQ(o.max_range, 0.0);
  f.camera.max_range = 0.45;
  PointCloud c = cloud_from_depth(f, o);
  EXPECT_TRUE(c.valid.empty());
  EXPECT_FLOAT_EQ(c.max_depth, 0.45f);
  f.camera.max_range = 4.0;
  c = cloud_from_depth(f, o);
  EXPECT_EQ(c.valid.size(), 160u * 120);
  EXPECT_FLOAT_EQ(c.max_depth, 4.0f);
  o.max_range = 0.45;  // the graph's own cut wins
  EXPECT_TRUE(cloud_from_depth(f, o).valid.empty());
}

// Mixed pixels between a silhouette and the floor behind it (flying pixels,
// stereo streaks, a phone's smoothing) are dropped; a clean edge keeps both
// sides, and a far wall's quantization steps are not mistaken for jumps.
TEST(CloudFromDepth, VeilFilterDropsMixedPixelsOnly) {
  DepthFrame f;
  f.camera = {160, 120, 80.0, 80.0, 79.5, 59.5, 0.05, 10.0, {}};
  f.depth.assign(160 * 120, 0.8f);  // floor 0.8 m away
  f.flags.assign(160 * 120, kPixelValid);
  for (int v = 40; v < 80; ++v)
    for (int u = 60; u < 100; ++u) f.depth[v * 160 + u] = 0.3f;  // a box top, 50 cm nearer
  // Left edge: a ramp of four mixed pixels 10 cm apart along the ray and at
  // most 1 cm across it (under 6 degrees); right edge: a clean step.
  for (int v = 40; v < 80; ++v)
    for (int k = 1; k <= 4; ++k) f.depth[v * 160 + 60 - k] = 0.3f + 0.1f * static_cast<float>(k);
  CloudOptions o = kNoCrop;
  o.veil_deg = 8;
  const PointCloud c = cloud_from_depth(f, o);
  auto valid = [&](int u, int v) { return std::isfinite(c.points[v * 160 + u][2]); };
  for (int v = 41; v < 79; ++v) {
    for (int k = 1; k <= 4; ++k) EXPECT_FALSE(valid(60 - k, v)) << v << " " << k;  // the ramp
    EXPECT_TRUE(valid(60, v));   // the box's edge pixel
    EXPECT_TRUE(valid(99, v));   // clean step: both sides stay
    EXPECT_TRUE(valid(100, v));
  }
  EXPECT_EQ(cloud_from_depth(f, kNoCrop).valid.size(), 160u * 120u);  // off: everything
  // A wall at 5 m in Kinect v1 steps of 8 cm every few pixels: no jump.
  DepthFrame wall = f;
  for (int v = 0; v < 120; ++v)
    for (int u = 0; u < 160; ++u) wall.depth[v * 160 + u] = 5.0f + 0.08f * static_cast<float>((u + (v % 2)) / 3);
  EXPECT_EQ(cloud_from_depth(wall, o).valid.size(), 160u * 120u);
}

// A camera that smooths its depth (a phone's LiDAR over 5x5 pixels) blurs a
// box's edge into a ramp of steps that, next to its noise model's sigma (the
// averaged noise, 6 mm at 50 cm), are no jump for independent pixels (3 sqrt 2
// sigma = 25 mm); its neighbours' errors correlate by 4/5, so the difference
// of two is 0.63 sigma and 2 cm steps are a jump.
TEST(CloudFromDepth, ASmoothedEdgesRampIsMixedPixels) {
  DepthFrame f;
  f.camera = {256, 192, 205.0, 205.0, 127.5, 95.5, 0.2, 5.0, {}};
  f.camera.noise.sigma0 = 0.002;
  f.camera.noise.sigma1 = 0.008;
  f.depth.assign(256 * 192, 0.6f);  // the table behind, 60 cm
  f.flags.assign(256 * 192, kPixelValid);
  for (int v = 60; v < 130; ++v)
    for (int u = 100; u < 160; ++u) f.depth[v * 256 + u] = 0.5f;  // a box's front, 10 cm nearer
  // Its left edge smoothed into 4 steps of 2 cm (under 8 degrees of the ray).
  for (int v = 60; v < 130; ++v)
    for (int k = 1; k <= 4; ++k) f.depth[v * 256 + 100 - k] = 0.5f + 0.02f * static_cast<float>(k);
  CloudOptions o = kNoCrop;
  o.veil_deg = 8;
  auto ramp_kept = [&](const PointCloud& c) {
    int kept = 0;
    for (int v = 62; v < 128; ++v)
      for (int k = 1; k <= 3; ++k) kept += std::isfinite(c.points[v * 256 + 100 - k][2]);
    return kept;
  };
  EXPECT_EQ(ramp_kept(cloud_from_depth(f, o)), 66 * 3) << "independent pixels: each step is within the noise";
  f.camera.noise.smoothing_px = 2;
  const PointCloud smoothed = cloud_from_depth(f, o);
  EXPECT_EQ(ramp_kept(smoothed), 0);
  EXPECT_TRUE(std::isfinite(smoothed.points[90 * 256 + 100][2]));  // the box's edge stays
  EXPECT_TRUE(std::isfinite(smoothed.points[90 * 256 + 90][2]));   // and the table
}

TEST(RansacPlane, NormalWithinOneDegreeUnderNoiseAndOutliers) {
  for (const Vector3d& n : {Vector3d(0, -0.7, -0.7).normalized(), Vector3d(0.2, 0.1, -1).normalized()}) {
    const DepthFrame f = plane_frame(n, 0.5, 0.005, 3, 0.3);  // 5 mm noise, 30 % outliers
    const PointCloud c = cloud_from_depth(f, kNoCrop);
    RansacOptions o;
    o.seed = 11;
    const PlaneEstimate p = ransac_plane(c, o);
    ASSERT_TRUE(p.found);
    EXPECT_LT(angle_deg(p.normal, n), 1.0);
    EXPECT_NEAR(std::abs(p.d), 0.5, 0.005);
    EXPECT_GT(p.d, 0);  // oriented towards the camera
    // ~70 % inliers (5 mm noise, 12 mm threshold keeps ~98 % of them).
    EXPECT_NEAR(static_cast<double>(p.inliers) / static_cast<double>(c.valid.size()), 0.7 * 0.98, 0.03);
    EXPECT_EQ(p.inliers + p.outliers, c.valid.size());
  }
}

// The RANSAC plane is refitted once over the band of its best 3-point
// sample: that band is the sample's, tilted, and the fit keeps part of the
// tilt (by another amount each frame). The robust pose iterates, down-weighting
// the band's edges, to the plane its own weights agree with.
TEST(RansacPlane, TheRobustPoseConvergesWhereOneRefitStops) {
  const Vector3d n = Vector3d(0, -0.6, -0.8).normalized();
  std::vector<double> plain, robust;
  for (std::uint64_t seed = 1; seed <= 21; ++seed) {
    const PointCloud c = cloud_from_depth(plane_frame(n, 0.5, 0.006, seed), kNoCrop);
    RansacOptions o;
    o.threshold = 0.015;  // 2.5 sigma
    o.seed = static_cast<std::int64_t>(seed);
    const PlaneEstimate p = ransac_plane(c, o);
    ASSERT_TRUE(p.found);
    const auto pose = perception::robust_plane_pose(c, p);
    ASSERT_TRUE(pose.has_value());
    EXPECT_GT(pose->d, 0);  // oriented as the estimate: towards the camera
    plain.push_back(angle_deg(p.normal, n));
    robust.push_back(angle_deg(pose->normal, n));
  }
  // Measured: 0.031 -> 0.018 deg median over the 21 seeds.
  EXPECT_LT(median(robust), 0.75 * median(plain)) << median(robust) << " vs " << median(plain);
}

TEST(RansacPlane, TheRobustPoseNeedsAPlaneOfThisCloud) {
  const PointCloud c = cloud_from_depth(plane_frame(Vector3d(0, 0, -1), 0.5, 0.005, 1), kNoCrop);
  EXPECT_FALSE(perception::robust_plane_pose(c, PlaneEstimate{}).has_value());
  PlaneEstimate p = ransac_plane(c, {});
  ASSERT_TRUE(p.found);
  EXPECT_TRUE(perception::robust_plane_pose(c, p).has_value());
  p.inlier_mask.resize(10);
  EXPECT_FALSE(perception::robust_plane_pose(c, p).has_value());
}

TEST(RansacPlane, SeededAndDeterministic) {
  const PointCloud c = cloud_from_depth(plane_frame(Vector3d(0, -1, -1).normalized(), 0.4, 0.006, 5, 0.4), kNoCrop);
  RansacOptions o;
  o.seed = 3;
  const PlaneEstimate a = ransac_plane(c, o), b = ransac_plane(c, o);
  EXPECT_EQ(a.normal, b.normal);
  EXPECT_EQ(a.inliers, b.inliers);
}

// Threshold 0 with a camera that gives no noise model: the band comes from
// the plane's own residuals (2.5 robust sigmas), narrower than the
// fallback's first pass, or wider when max_widening allows. The outliers (30 %, spread over 20-70 cm)
// and an object's flat base 8 mm in front of the plane do not move it.
TEST(RansacPlane, UnknownNoiseIsMeasuredFromThePlanesResiduals) {
  const Vector3d n(0, 0, -1);  // facing the camera: the depth noise is the distance noise
  double widening = 1.0, min_threshold = 0.002;
  auto plane = [&](double sigma, const char* noise) {
    DepthFrame f = plane_frame(n, 0.5, sigma, 7, 0.3);
    for (int v = 80; v < 100; ++v)
      for (int u = 20; u < 140; ++u) f.depth[v * 160 + u] -= 0.008f;
    const PointCloud c = cloud_from_depth(f, kNoCrop);
    RansacOptions o;
    o.threshold = 0;
    o.noise = noise;
    o.max_widening = widening;
    o.min_threshold = min_threshold;
    o.seed = 5;
    const PlaneEstimate p = ransac_plane(c, o);
    EXPECT_TRUE(p.found) << sigma;
    EXPECT_LT(angle_deg(p.normal, n), 1.0) << sigma;
    // The first pass's least-squares refit over 12 mm leans on the object
    // (an eighth of the plane 8 mm up pulls it ~1-2 mm); the band does not add to it.
    EXPECT_NEAR(p.d, 0.5, 0.003) << sigma;
    return p;
  };
  // Within 35 % of 2.5 sigma, so that a camera 3 x noisier gets a band about
  // 3 x wider. Measured: +0.5 % at 1 mm; +28 % at 3 mm and +23 % at 8 mm,
  // where the object's base, 2.7 and 1 sigma up, is inside the residuals'
  // spread and counts as noise.
  EXPECT_NEAR(plane(0.001, "auto").band, 2.5 * 0.001, 0.35 * 2.5 * 0.001);
  EXPECT_NEAR(plane(0.003, "auto").band, 2.5 * 0.003, 0.35 * 2.5 * 0.003);
  // Noisier than the fallback (12 mm) assumes: the fallback, unless widening
  // is allowed; then wider, the plane recounted.
  EXPECT_DOUBLE_EQ(plane(0.008, "auto").band, 0.012);
  widening = 3.0;
  const PlaneEstimate wide = plane(0.008, "auto");
  EXPECT_NEAR(wide.band, 2.5 * 0.008, 0.35 * 2.5 * 0.008);
  EXPECT_GT(wide.inliers, plane(0.008, "model").inliers);
  widening = 1.0;
  EXPECT_DOUBLE_EQ(plane(0.001, "model").band, 0.012);  // not measured: the fallback
  EXPECT_DOUBLE_EQ(plane(0.0, "auto").band, 0.002);     // noiseless: min_threshold
  min_threshold = 0.02;  // above the first band: it wins
  EXPECT_DOUBLE_EQ(plane(0.001, "auto").band, 0.02);
  min_threshold = 0.002;
  // A camera with a noise model: its model, unless told to measure.
  DepthFrame f = plane_frame(n, 0.5, 0.001, 7, 0.3);
  f.camera.noise.sigma0 = 0.004;
  RansacOptions o;
  o.threshold = 0;
  EXPECT_DOUBLE_EQ(ransac_plane(cloud_from_depth(f, kNoCrop), o).band, 0.01);
  o.noise = "estimate";
  EXPECT_NEAR(ransac_plane(cloud_from_depth(f, kNoCrop), o).band, 2.5 * 0.001, 0.35 * 2.5 * 0.001);
}

// A stereo camera at 20 cm has 0.3 mm of noise, but its depth comes in 1 mm
// units: rounded, an error of 0.29 mm more, uniform. A band of 2.5 sigma of
// the camera's noise alone (0.75 mm) then holds only part of a flat table,
// and the rest stands out of it as objects; with the rounding in the model it
// holds the table.
TEST(RansacPlane, TheDepthUnitsRoundingIsPartOfTheNoiseTheBandAllowsFor) {
  const Vector3d n = Vector3d(0, -0.5, -1).normalized();  // a table seen obliquely: every rounding phase
  DepthFrame f = plane_frame(n, 0.2, 0.0003, 11);
  for (float& z : f.depth) z = std::round(z * 1000.0f) / 1000.0f;
  f.camera.noise.sigma0 = 0.0003;
  RansacOptions o;
  o.threshold = 0;
  o.seed = 3;
  auto share = [&](double quantum) {
    f.camera.noise.quantum = quantum;
    const PointCloud c = cloud_from_depth(f, kNoCrop);
    const PlaneEstimate p = ransac_plane(c, o);
    EXPECT_TRUE(p.found);
    EXPECT_LT(angle_deg(p.normal, n), 1.0);
    EXPECT_NEAR(p.band, 2.5 * std::sqrt(0.0003 * 0.0003 + quantum * quantum / 12), 1e-9);
    return static_cast<double>(p.inliers) / static_cast<double>(c.valid.size());
  };
  const double without = share(0.0), with = share(0.001);
  EXPECT_LT(without, 0.95);
  EXPECT_GT(with, 0.98);
}

TEST(RansacPlane, DegenerateClouds) {
  PointCloud empty;
  EXPECT_FALSE(ransac_plane(empty, {}).found);
  DepthFrame f = plane_frame(Vector3d(0, 0, -1), 0.5, 0, 1);
  for (auto& z : f.depth) z = std::nanf("");
  const PlaneEstimate blind = ransac_plane(cloud_from_depth(f, kNoCrop), {});
  EXPECT_FALSE(blind.found);
  // No depth: no plane could have been found, so the plane modes cannot judge
  // the frame (the gate's blind_hold_s); nor with fewer valid points than min_inliers.
  EXPECT_FALSE(blind.enough_points);
  const PlaneEstimate flat = ransac_plane(cloud_from_depth(plane_frame(Vector3d(0, 0, -1), 0.5, 0, 1), kNoCrop), {});
  EXPECT_TRUE(flat.found);
  EXPECT_TRUE(flat.enough_points);
  RansacOptions many;
  many.min_inliers = static_cast<std::int64_t>(flat.inliers) + 1;
  EXPECT_FALSE(ransac_plane(cloud_from_depth(plane_frame(Vector3d(0, 0, -1), 0.5, 0, 1), kNoCrop), many).enough_points);
}

// A vertical cylinder (axis along camera y) of radius r, its nearest point
// at depth z0, seen by the 160x120 test camera; pixels that miss it stay 0.
DepthFrame cylinder_frame(double r, double z0, double noise, std::uint64_t seed) {
  DepthFrame f;
  f.camera = {160, 120, 80.0, 80.0, 79.5, 59.5, 0.05, 5.0, {}};
  f.depth.assign(160 * 120, 0.0f);
  f.flags.assign(160 * 120, kPixelValid);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, noise);
  const double zc = z0 + r;  // axis at x = 0, z = zc
  for (int v = 0; v < 120; ++v)
    for (int u = 0; u < 160; ++u) {
      const double a = (u - 79.5) / 80.0;  // x = a z on the ray; (a z)^2 + (z - zc)^2 = r^2
      const double qa = a * a + 1, qb = -2 * zc, qc = zc * zc - r * r;
      const double disc = qb * qb - 4 * qa * qc;
      if (disc < 0) continue;
      f.depth[v * 160 + u] = static_cast<float>((-qb - std::sqrt(disc)) / (2 * qa) + g(rng));
    }
  return f;
}

TEST(RansacPlane, CurvatureTellsAFlatPlaneFromAPotSide) {
  // Flat under 5 mm noise: well below 1/m. A radius-10 cm cylinder (a pot's
  // side) holds a RANSAC "plane" band whose curvature is ~1/r = 10 /m.
  const PointCloud flat = cloud_from_depth(plane_frame(Vector3d(0, -0.3, -1).normalized(), 0.5, 0.005, 2), kNoCrop);
  const PlaneEstimate p = ransac_plane(flat, {});
  ASSERT_TRUE(p.found);
  EXPECT_LT(p.curvature, 1.0);
  const PointCloud pot = cloud_from_depth(cylinder_frame(0.1, 0.25, 0.003, 3), kNoCrop);
  const PlaneEstimate q = ransac_plane(pot, {});
  ASSERT_TRUE(q.found);
  EXPECT_GT(q.curvature, 6.5);
  EXPECT_LT(q.curvature, 15.0);
  // Span: the band of the pot is narrow across the axis.
  EXPECT_LT(q.span[1], 0.16);
}

// A flat wall seen frontally at `z` by a w x h camera with focal length f
// (pixels), Gaussian depth noise `noise` (m).
DepthFrame wall_frame(int w, int h, double f, double z, double noise, std::uint64_t seed) {
  DepthFrame out;
  out.camera = {w, h, f, f, 0.5 * (w - 1), 0.5 * (h - 1), 0.05, 5.0, {}};
  out.depth.assign(static_cast<std::size_t>(w) * h, 0.0f);
  out.flags.assign(out.depth.size(), kPixelValid);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, noise);
  for (auto& d : out.depth) d = static_cast<float>(z + g(rng));
  return out;
}

// The curvature of a flat plane must not depend on how the image's pixel
// grid falls into tiles. With tiles ~38 px wide (a 192x256 phone LiDAR frame
// in 5 columns), thinning a tile by a stride over its row-major pixel list
// kept two image columns only, the quadric's u^2 term was unconstrained, and
// a flat door read 100-600 /m. A 2D grid sample keeps the tile's extent in
// both directions.
TEST(RansacPlane, CurvatureOfAFlatWallDoesNotDependOnTheTileWidth) {
  for (const auto& [w, h] : std::vector<std::pair<int, int>>{{192, 256}, {190, 240}, {160, 120}, {224, 172}}) {
    // 2 mm noise at 0.5 m: a smooth wall for any camera in this range.
    const PointCloud c = cloud_from_depth(wall_frame(w, h, 0.9 * w, 0.5, 0.002, 7), kNoCrop);
    RansacOptions o;
    const PlaneEstimate p = ransac_plane(c, o);
    ASSERT_TRUE(p.found) << w << "x" << h;
    EXPECT_LT(p.curvature, 1.0) << w << "x" << h;
  }
}

TEST(RansacPlane, AxisConstrainedFindsTheSmallerHorizontalPlane) {
  // 70 % of the view a wall (normal -z), the lower rows a floor (normal -y):
  // unconstrained RANSAC takes the wall, constrained to "up" (-y) the floor.
  DepthFrame f = plane_frame(Vector3d(0, 0, -1), 0.6, 0.002, 4);
  const DepthFrame floor = plane_frame(Vector3d(0, -1, 0), 0.2, 0.002, 5);
  for (int v = 84; v < 120; ++v)
    for (int u = 0; u < 160; ++u) f.depth[v * 160 + u] = floor.depth[v * 160 + u];
  const PointCloud c = cloud_from_depth(f, kNoCrop);
  RansacOptions o;
  EXPECT_LT(angle_deg(ransac_plane(c, o).normal, Vector3d(0, 0, 1)), 2.0);
  PlaneConstraint horizontal;
  horizontal.axis = Vector3d(0, -1, 0);
  const PlaneEstimate p = ransac_plane(c, o, horizontal);
  ASSERT_TRUE(p.found);
  EXPECT_LT(angle_deg(p.normal, Vector3d(0, 1, 0)), 2.0);
  EXPECT_NEAR(std::abs(p.d), 0.2, 0.005);
  // Over a subset: the wall's points only -> no horizontal plane.
  std::vector<int> wall;
  for (int i : c.valid)
    if (i / 160 < 80) wall.push_back(i);
  EXPECT_FALSE(ransac_plane(c, wall, o, horizontal).found);
}

TEST(LowestLevel, FindsTheCounterUnderAWallNotTheWall) {
  // Heights along up = -y: a wall spread evenly over 0-12 cm, a counter at
  // -3 cm (a peak) and a shelf at +20 cm; the lowest peak is the counter.
  PointCloud c;
  std::mt19937_64 rng(3);
  std::normal_distribution<double> noise(0, 0.002);
  auto add = [&](double h) {
    c.points.push_back({0.0f, static_cast<float>(-(h + noise(rng))), 0.5f});
    c.valid.push_back(static_cast<int>(c.points.size() - 1));
  };
  for (int i = 0; i < 1200; ++i) add(0.12 * i / 1200.0);
  const Vector3d up(0, -1, 0);
  const auto wall = lowest_level(c, c.valid, up, 0.01, 40);
  EXPECT_FALSE(wall.has_value()) << *wall;  // a wall only
  for (int i = 0; i < 300; ++i) add(-0.03);
  for (int i = 0; i < 300; ++i) add(0.20);
  const auto level = lowest_level(c, c.valid, up, 0.01, 40);
  ASSERT_TRUE(level.has_value());
  EXPECT_NEAR(*level, -0.03, 0.004);
  // A counter the wall rises from (a pot standing on it): still found.
  PointCloud d;
  std::swap(c, d);
  for (int i = 0; i < 1200; ++i) add(0.12 * i / 1200.0);
  for (int i = 0; i < 250; ++i) add(0.0);
  const auto base = lowest_level(c, c.valid, up, 0.01, 40);
  ASSERT_TRUE(base.has_value());
  EXPECT_NEAR(*base, 0.0, 0.006);
}

TEST(RansacPlane, GravityHypothesesFindAFloorWithFewPoints) {
  // 15 % of the points on a floor (normal -y in the camera frame), the rest
  // scattered: with the gravity hint a third of the hypotheses are horizontal
  // through one point, so 30 iterations find the floor.
  PointCloud c;
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-0.5, 0.5), depth(0.3, 1.0);
  for (int i = 0; i < 4000; ++i) {
    const bool floor = i % 20 < 3;
    const double x = u(rng), z = depth(rng);
    const double y = floor ? 0.25 : 0.25 * u(rng) - 0.02;
    c.points.push_back({static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)});
    c.valid.push_back(i);
  }
  RansacOptions o;
  o.iterations = 30;
  o.min_inliers = 100;
  o.gravity_hypotheses = true;
  PlaneConstraint gravity;
  gravity.up = Vector3d(0, -1, 0);
  const PlaneEstimate p = ransac_plane(c, o, gravity);
  ASSERT_TRUE(p.found);
  EXPECT_LT(angle_deg(p.normal, Vector3d(0, 1, 0)), 1.0);
  EXPECT_NEAR(std::abs(p.d), 0.25, 0.003);
  EXPECT_GE(p.inliers, 600u);
  // An unorganized cloud has no grid: a clear error, not a crash.
  EXPECT_THROW(grid_components(c, p.inlier_mask, 0.02, 1), std::invalid_argument);
}

// A noise-free depth frame of a scene from a camera pose (the simulator's ray caster).
DepthFrame rendered_frame(const sources::Scene& scene, const CameraIntrinsics& cam, const sources::CameraPose& pose) {
  const sources::IdealRender r = sources::render_ideal(scene, cam, pose);
  DepthFrame f;
  f.camera = cam;
  f.depth.assign(r.depth.size(), 0.0f);
  f.flags.assign(r.depth.size(), kPixelValid);
  for (std::size_t i = 0; i < r.depth.size(); ++i) {
    if (r.primitive[i] < 0) f.flags[i] = kPixelNoReturn;
    else f.depth[i] = static_cast<float>(r.depth[i]);
  }
  return f;
}
sources::Primitive bounded_plane(const Vector3d& centre, const Vector3d& normal, double half_x, double half_y) {
  return {sources::Shape::kPlane, Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), normal).toRotationMatrix(),
          centre, {half_x, half_y, 0}, -1, false, ""};
}

// A shelf at eye level: a back wall (y = 0.3), a board whose top is at
// z = 0.60 seen nearly edge-on from `above` (6 cm) over it, and what the test
// puts on or near it. World z is up.
struct ShelfView {
  sources::Scene scene;
  CameraIntrinsics cam{160, 120, 80.0, 80.0, 79.5, 59.5, 0.05, 10.0, {}};
  sources::CameraPose pose;
  ShelfView(bool board = true, double above = 0.06) {
    scene.primitives.push_back(bounded_plane({0, 0.3, 0.6}, Vector3d(0, -1, 0), 0.5, 0.5));
    if (board) scene.primitives.push_back({sources::Shape::kBox, Eigen::Matrix3d::Identity(), {0, 0.15, 0.59},
                                           {0.4, 0.15, 0.01}, -1, false, "board"});
    const Vector3d eye(0, -0.4, 0.6 + above);
    pose = {sources::look_at(eye, {0, 0.15, 0.6}), eye};
  }
  void add_box(const Vector3d& centre, const Vector3d& half, const std::string& name) {
    scene.primitives.push_back({sources::Shape::kBox, Eigen::Matrix3d::Identity(), centre, half, 0, false, name});
  }
  Vector3d camera(const Vector3d& world) const { return pose.rotation.transpose() * (world - pose.position); }
  Vector3d up() const { return pose.rotation.transpose() * Vector3d::UnitZ(); }
  PointCloud cloud() const { return cloud_from_depth(rendered_frame(scene, cam, pose), kNoCrop); }
};

PlaneEstimate wall_of(const PointCloud& c) {
  RansacOptions o;
  o.threshold = 0.01;
  return ransac_plane(c, o);
}

TEST(BaseSupport, AShelfsBoardSeenEdgeOnIsFoundFromWhatStandsOnIt) {
  ShelfView v;
  v.add_box({-0.1, 0.15, 0.66}, {0.04, 0.04, 0.06}, "jar");  // base on the board's top
  const PointCloud c = v.cloud();
  const PlaneEstimate wall = wall_of(c);
  ASSERT_TRUE(wall.found);
  ASSERT_LT(angle_deg(wall.normal, v.pose.rotation.transpose() * Vector3d::UnitY()), 2.0);  // the wall is the plane
  const auto s = find_base_support(c, wall, v.up(), BaseSupportOptions{});
  ASSERT_TRUE(s.has_value());
  EXPECT_EQ(s->objects, 1u);
  EXPECT_TRUE(s->plane.from_bases);
  EXPECT_EQ(s->plane.orientation, Orientation::kHorizontal);
  EXPECT_LT(angle_deg(s->plane.normal, v.up()), 1.0);
  // The board's top is its level: the jar's base lies on it.
  const Vector3d n(s->plane.normal[0], s->plane.normal[1], s->plane.normal[2]);
  EXPECT_NEAR(n.dot(v.camera({-0.1, 0.15, 0.60})) + s->plane.d, 0.0, 0.006);
  EXPECT_GT(s->explained, wall.inliers + s->supported_points);  // the board's own points too
  // The jar seen from the side: its centre is behind its front face (the
  // visible face alone puts it 4 cm nearer), grasped across the view.
  PlaneObjectsOptions o;
  o.min_height = 0.01;
  const Objects found = objects_on_plane(c, s->plane, o);
  ASSERT_EQ(found.objects.size(), 1u);
  const DetectedObject& jar = found.objects[0];
  const Vector3d centre(jar.centroid[0], jar.centroid[1], jar.centroid[2]);
  EXPECT_LT((centre - v.camera({-0.1, 0.15, 0.66})).norm(), 0.015);
  const Vector3d g0(jar.grasp[0][0], jar.grasp[0][1], jar.grasp[0][2]), g1(jar.grasp[1][0], jar.grasp[1][1], jar.grasp[1][2]);
  EXPECT_LT(std::abs((g1 - g0).normalized().dot(centre.normalized())), 0.1);  // across the view
  EXPECT_NEAR((g1 - g0).norm(), 0.08, 0.015);
}

TEST(BaseSupport, ABoardSeenFromAboveIsFoundThoughWhatStandsOnItJoinsItsTop) {
  // From 12 cm above the board its top is a wide band of points, and the jar
  // and can standing at its front edge join that band on the grid: one part,
  // 12 cm thick, too thick to be a support. Its densest level (the board's
  // top) is one.
  ShelfView v(true, 0.12);
  v.cam = {320, 240, 160.0, 160.0, 159.5, 119.5, 0.05, 10.0, {}};  // its rows join (3 mm pixels, 2 cm gap)
  v.add_box({-0.1, 0.04, 0.66}, {0.04, 0.04, 0.06}, "jar");
  v.add_box({0.15, 0.035, 0.655}, {0.035, 0.035, 0.055}, "can");
  const PointCloud c = v.cloud();
  const PlaneEstimate wall = wall_of(c);
  ASSERT_TRUE(wall.found);
  ASSERT_LT(angle_deg(wall.normal, v.pose.rotation.transpose() * Vector3d::UnitY()), 2.0);
  const auto s = find_base_support(c, wall, v.up(), BaseSupportOptions{});
  ASSERT_TRUE(s.has_value());
  EXPECT_GE(s->objects, 2u);  // the parts standing on it: the jar's top may part from its front on the grid
  EXPECT_LT(angle_deg(s->plane.normal, v.up()), 1.0);
  const Vector3d n(s->plane.normal[0], s->plane.normal[1], s->plane.normal[2]);
  EXPECT_NEAR(n.dot(v.camera({0, 0.15, 0.60})) + s->plane.d, 0.0, 0.006);
  // ... and the analyser on it finds the jar and the can.
  PlaneObjectsOptions o;
  o.min_height = 0.01;
  const Objects found = objects_on_plane(c, s->plane, o);
  ASSERT_EQ(found.objects.size(), 2u);
  for (const DetectedObject& ob : found.objects) {
    const Vector3d centre(ob.centroid[0], ob.centroid[1], ob.centroid[2]);
    EXPECT_LT(std::min((centre - v.camera({-0.1, 0.04, 0.66})).norm(), (centre - v.camera({0.15, 0.035, 0.655})).norm()), 0.02);
  }
  // A lever's bar before its tall backplate, at the same resolution: a level
  // band wider than min_span, and the plate goes on below it: no support.
  ShelfView door(false, 0.12);
  door.cam = v.cam;
  door.add_box({0, 0.27, 0.62}, {0.03, 0.03, 0.06}, "backplate");
  door.add_box({0.04, 0.22, 0.64}, {0.08, 0.02, 0.008}, "bar");
  const PointCloud d = door.cloud();
  EXPECT_FALSE(find_base_support(d, wall_of(d), door.up(), BaseSupportOptions{}));
}

TEST(BaseSupport, GravitysTiltDoesNotTiltTheSupport) {
  // A hand's tremor tilts the accelerometer's gravity by several degrees; the
  // support's plane comes from its top line and the wall, so it stays level.
  ShelfView v;
  v.add_box({-0.1, 0.15, 0.66}, {0.04, 0.04, 0.06}, "jar");
  v.add_box({0.15, 0.12, 0.655}, {0.035, 0.035, 0.055}, "can");
  const PointCloud c = v.cloud();
  const PlaneEstimate wall = wall_of(c);
  for (double roll_deg : {-8.0, 8.0}) {
    const Vector3d tilted = Eigen::AngleAxisd(roll_deg * M_PI / 180, Vector3d::UnitZ()) * v.up();
    const auto s = find_base_support(c, wall, tilted, BaseSupportOptions{});
    ASSERT_TRUE(s.has_value()) << roll_deg;
    EXPECT_EQ(s->objects, 2u) << roll_deg;
    EXPECT_LT(angle_deg(s->plane.normal, v.up()), 1.5) << roll_deg;
  }
  // Beyond the tilt it allows, no support is claimed.
  BaseSupportOptions strict;
  strict.max_tilt_deg = 3;
  EXPECT_FALSE(find_base_support(c, wall, Eigen::AngleAxisd(8 * M_PI / 180, Vector3d::UnitZ()) * v.up(), strict));
}

TEST(BaseSupport, NothingStandsOnAHandleAnEmptyBoardOrAir) {
  {  // a door's lever: a bar in front of the wall, on nothing
    ShelfView v(false);
    v.add_box({0, 0.25, 0.62}, {0.06, 0.03, 0.01}, "lever");
    const PointCloud c = v.cloud();
    EXPECT_FALSE(find_base_support(c, wall_of(c), v.up(), BaseSupportOptions{}));
  }
  {  // two tall boxes rising from below the view, on no board: a level slice
     // through both is no support (they go on below it)
    ShelfView v(false);
    v.add_box({-0.1, 0.15, 0.60}, {0.04, 0.04, 0.15}, "tall");
    v.add_box({0.15, 0.15, 0.60}, {0.035, 0.035, 0.15}, "taller");
    const PointCloud c = v.cloud();
    EXPECT_FALSE(find_base_support(c, wall_of(c), v.up(), BaseSupportOptions{}));
  }
  {  // an empty board
    ShelfView v;
    const PointCloud c = v.cloud();
    EXPECT_FALSE(find_base_support(c, wall_of(c), v.up(), BaseSupportOptions{}));
  }
  {  // a box hanging 4 cm above the board
    ShelfView v;
    v.add_box({-0.1, 0.15, 0.70}, {0.04, 0.04, 0.06}, "hanging");
    const PointCloud c = v.cloud();
    EXPECT_FALSE(find_base_support(c, wall_of(c), v.up(), BaseSupportOptions{}));
  }
  {  // switched off
    ShelfView v;
    v.add_box({-0.1, 0.15, 0.66}, {0.04, 0.04, 0.06}, "jar");
    const PointCloud c = v.cloud();
    BaseSupportOptions off;
    off.enabled = false;
    EXPECT_FALSE(find_base_support(c, wall_of(c), v.up(), off));
    // A plane that is not a wall (its normal is up) holds no edge-on support.
    PlaneEstimate floor = wall_of(c);
    floor.normal = {v.up().x(), v.up().y(), v.up().z()};
    EXPECT_FALSE(find_base_support(c, floor, v.up(), BaseSupportOptions{}));
  }
}

TEST(BaseSupport, OnACoarseGridWhatStandsOnTheBoardIsFoundFromEveryViewHeight) {
  // 80x60 pixels over 90 deg: at 55 cm a pixel covers 14 mm, more than the
  // band. An object's lowest row clear of the band may lie up to a pixel's
  // footprint above the board's top; from 3 to 19 cm above the board the jar
  // and the can both stand on it.
  for (int above_cm = 3; above_cm <= 19; ++above_cm) {
    ShelfView v(true, above_cm / 100.0);
    v.cam = {80, 60, 40.0, 40.0, 39.5, 29.5, 0.05, 10.0, {}};
    v.add_box({-0.1, 0.15, 0.66}, {0.04, 0.04, 0.06}, "jar");
    v.add_box({0.15, 0.12, 0.655}, {0.035, 0.035, 0.055}, "can");
    const PointCloud c = v.cloud();
    const auto s = find_base_support(c, wall_of(c), v.up(), BaseSupportOptions{});
    ASSERT_TRUE(s.has_value()) << above_cm << " cm above";
    EXPECT_EQ(s->objects, 2u) << above_cm << " cm above";
  }
}

// Below a shelf's upper board the camera sees more of the board's underside
// than of the table below: the underside is the largest plane, horizontal,
// and holds nothing for the hand. Passed over, the table is the plane; a
// table seen from above stays the plane.
TEST(BelowCeiling, ABoardsUndersideAboveTheCameraIsPassedOverForTheTableBelow) {
  sources::Scene s;
  s.primitives.push_back(bounded_plane({0, 0.3, 0.8}, -Vector3d::UnitZ(), 0.5, 0.4));  // the board's underside
  s.primitives.push_back(bounded_plane({0, 0.3, 0.3}, Vector3d::UnitZ(), 0.25, 0.2));  // the table
  const CameraIntrinsics cam{160, 120, 80.0, 80.0, 79.5, 59.5, 0.05, 10.0, {}};
  const Vector3d eye(0, -0.2, 0.65);
  const sources::CameraPose pose{sources::look_at(eye, {0, 0.3, 0.62}), eye};
  const PointCloud c = cloud_from_depth(rendered_frame(s, cam, pose), kNoCrop);
  const Vector3d up = pose.rotation.transpose() * Vector3d::UnitZ();
  RansacOptions o;
  o.threshold = 0.01;
  const PlaneEstimate largest = ransac_plane(c, o);
  ASSERT_TRUE(largest.found);
  auto height = [&](const PlaneEstimate& p) {  // of the plane's points in the world, at their centre
    Vector3d mean = Vector3d::Zero();
    std::size_t k = 0;
    for (int i : c.valid)
      if (p.inlier_mask[static_cast<std::size_t>(i)]) mean += Vector3d(c.points[i][0], c.points[i][1], c.points[i][2]), ++k;
    return (pose.rotation * (mean / static_cast<double>(k)) + pose.position).z();
  };
  ASSERT_NEAR(height(largest), 0.8, 0.01) << "the underside is the largest plane";
  const PlaneEstimate passed = below_ceiling(c, largest, o, up, 15);
  ASSERT_TRUE(passed.found);
  EXPECT_NEAR(height(passed), 0.3, 0.01);
  EXPECT_LT(angle_deg(passed.normal, up), 2.0);
  EXPECT_EQ(passed.inliers + passed.outliers, c.valid.size());  // counted over the whole view
  // From above the underside's level, the underside is a floor: it stays.
  const Vector3d high(0, -0.2, 1.0);
  const sources::CameraPose above{sources::look_at(high, {0, 0.3, 0.8}), high};
  sources::Scene floor_only;
  floor_only.primitives.push_back(bounded_plane({0, 0.3, 0.8}, Vector3d::UnitZ(), 0.5, 0.4));
  const PointCloud c2 = cloud_from_depth(rendered_frame(floor_only, cam, above), kNoCrop);
  const PlaneEstimate top = ransac_plane(c2, o);
  ASSERT_TRUE(top.found);
  const PlaneEstimate kept = below_ceiling(c2, top, o, above.rotation.transpose() * Vector3d::UnitZ(), 15);
  EXPECT_EQ(kept.inliers, top.inliers);
  EXPECT_NEAR(kept.d, top.d, 1e-12);
}

// A wide view from above a table sees more floor than table: the floor is the
// largest plane, the table the one the hand heads for.
TEST(AimedPlane, TheTableTheHandHeadsForBeatsTheLargerFloorAroundIt) {
  sources::Scene s;
  s.primitives.push_back(bounded_plane({0, 0, 0}, Vector3d::UnitZ(), 0, 0));           // floor
  s.primitives.push_back(bounded_plane({0, 0, 0.7}, Vector3d::UnitZ(), 0.3, 0.2));     // table top
  const CameraIntrinsics cam{160, 120, 40.0, 40.0, 79.5, 59.5, 0.05, 10.0, {}};          // ~127 deg wide
  const Vector3d eye(0, -0.25, 1.2);
  const sources::CameraPose pose{sources::look_at(eye, {0, 0, 0.7}), eye};
  const PointCloud c = cloud_from_depth(rendered_frame(s, cam, pose), kNoCrop);
  RansacOptions o;
  o.threshold = 0.01;
  const PlaneEstimate largest = ransac_plane(c, o);
  ASSERT_TRUE(largest.found);
  // The largest is the floor: 1.2 m from the camera.
  EXPECT_NEAR(largest.d, 1.2, 0.01);
  AimOptions aim;
  aim.aim_deg = 15;
  const PlaneEstimate aimed = aimed_plane(c, largest, o, aim);
  EXPECT_TRUE(aimed.aimed);
  EXPECT_NEAR(aimed.d, 0.5, 0.01);  // the table top, 0.5 m below the camera
  EXPECT_LT(aimed.inliers, largest.inliers);
  EXPECT_GE(aimed.span[1], 0.3);
  // Off, or a separation the analysers' stacked supports cover: the largest.
  aim.aim_deg = 0;
  EXPECT_FALSE(aimed_plane(c, largest, o, aim).aimed);
  aim.aim_deg = 15;
  aim.min_separation = 0.8;
  EXPECT_NEAR(aimed_plane(c, largest, o, aim).d, 1.2, 0.01);
  // Aimed at the floor beside the table: the floor stays.
  const Vector3d eye2(0.9, -0.25, 1.2);
  const sources::CameraPose beside{sources::look_at(eye2, {0.9, 0.1, 0}), eye2};
  const PointCloud c2 = cloud_from_depth(rendered_frame(s, cam, beside), kNoCrop);
  const PlaneEstimate floor2 = ransac_plane(c2, o);
  aim.min_separation = 0.35;
  EXPECT_FALSE(aimed_plane(c2, floor2, o, aim).aimed);
}

TEST(ClassifyOrientation, HorizontalVerticalOblique) {
  PlaneEstimate p;
  p.found = true;
  Gravity g;
  g.known = true;
  g.down = {0, 1, 0};  // camera y down = gravity
  p.normal = {0, -1, 0};
  classify_orientation(p, g, 15);
  EXPECT_EQ(p.orientation, Orientation::kHorizontal);
  p.normal = {0, 0, -1};
  classify_orientation(p, g, 15);
  EXPECT_EQ(p.orientation, Orientation::kVertical);
  p.normal = {0, -0.7071, -0.7071};
  classify_orientation(p, g, 15);
  EXPECT_EQ(p.orientation, Orientation::kOblique);
  EXPECT_NEAR(p.angle_to_gravity_deg, 45, 0.01);
  classify_orientation(p, Gravity{}, 15);
  EXPECT_EQ(p.orientation, Orientation::kUnknown);
}

TEST(Morphology, OpeningRemovesThinPartsAndKeepsBlobs) {
  // A 12x12 blob with a 2-pixel-wide, 10-pixel-long bar sticking out.
  const int w = 30, h = 20;
  std::vector<std::uint8_t> m(w * h, 0);
  for (int v = 4; v < 16; ++v)
    for (int u = 2; u < 14; ++u) m[v * w + u] = 1;
  for (int v = 9; v < 11; ++v)
    for (int u = 14; u < 24; ++u) m[v * w + u] = 1;
  const auto opened = dilate(erode(m, w, h, 2), w, h, 2);
  for (int v = 4; v < 16; ++v)
    for (int u = 2; u < 14; ++u) EXPECT_EQ(opened[v * w + u], 1) << u << "," << v;
  for (int u = 14; u < 24; ++u) EXPECT_EQ(opened[10 * w + u], 0) << u;
}

TEST(Morphology, RunningCountFiltersMatchTheSquareWindowDefinition) {
  // Erosion: every pixel of the (2r+1)^2 window set and inside the image;
  // dilation: any pixel of it set. Random masks, several radii and sizes.
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const int w = 5 + trial % 7 * 3, h = 4 + trial % 5 * 4, r = trial % 4;
    std::vector<std::uint8_t> m(static_cast<std::size_t>(w) * h);
    for (auto& p : m) p = static_cast<std::uint8_t>(rng() % 4 != 0);
    const auto e = erode(m, w, h, r), d = dilate(m, w, h, r);
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        bool all = true, any = false;
        for (int dv = -r; dv <= r; ++dv) {
          for (int du = -r; du <= r; ++du) {
            const int x = u + du, y = v + dv;
            const bool in = x >= 0 && y >= 0 && x < w && y < h;
            const bool set = in && m[static_cast<std::size_t>(y) * w + x] != 0;
            all = all && set;
            any = any || set;
          }
        }
        ASSERT_EQ(e[static_cast<std::size_t>(v) * w + u] != 0, all) << trial << " " << u << "," << v;
        ASSERT_EQ(d[static_cast<std::size_t>(v) * w + u] != 0, any) << trial << " " << u << "," << v;
      }
    }
  }
}

TEST(ConvexHull, SquareAndInside) {
  const auto h = convex_hull({{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.5, 0.5}, {0.2, 0.7}});
  EXPECT_EQ(h.size(), 4u);
  EXPECT_TRUE(inside_convex(h, {0.5, 0.5}));
  EXPECT_FALSE(inside_convex(h, {1.5, 0.5}));
  EXPECT_FALSE(inside_convex({}, {0, 0}));
}

TEST(GridComponents, SplitsAtDepthGaps) {
  PointCloud c;
  c.width = 10;
  c.height = 1;
  for (int u = 0; u < 10; ++u) {
    c.points.push_back({static_cast<float>(u) * 0.005f, 0.0f, u < 5 ? 0.5f : 0.6f});
    c.valid.push_back(u);
  }
  const std::vector<std::uint8_t> mask(10, 1);
  const auto comps = grid_components(c, mask, 0.02, 2);
  ASSERT_EQ(comps.size(), 2u);
  EXPECT_EQ(comps[0].size(), 5u);
  EXPECT_TRUE(grid_components(c, mask, 0.02, 6).empty());
}

// bridge_holes: a run of pixels without depth between two parts of one
// surface (a dropout, a shadow) does not split it, while a gap wider than
// max_gap, a pixel with depth that is not in the mask (the table between two
// objects) or a run longer than max_gap spans still does.
TEST(GridComponents, BridgesRunsOfPixelsWithoutDepth) {
  // A row at 0.5 m, 2 mm a pixel (f = 250 px: max_gap 2 cm spans 10 px).
  auto row = [](int n) {
    PointCloud c;
    c.width = n;
    c.height = 1;
    c.camera.fx = c.camera.fy = 250;
    for (int u = 0; u < n; ++u) {
      c.points.push_back({static_cast<float>(u) * 0.002f, 0.0f, 0.5f});
      c.valid.push_back(u);
    }
    return c;
  };
  const float nan = std::numeric_limits<float>::quiet_NaN();
  auto hole = [&](PointCloud& c, int from, int to) {
    for (int u = from; u < to; ++u) c.points[u] = {nan, nan, nan};
    std::erase_if(c.valid, [&](int i) { return i >= from && i < to; });
  };
  PointCloud c = row(20);
  hole(c, 5, 9);  // 4 pixels without depth: the parts are 1 cm apart
  std::vector<std::uint8_t> mask(20, 0);
  for (int i : c.valid) mask[i] = 1;
  EXPECT_EQ(grid_components(c, mask, 0.02, 1).size(), 2u);
  ASSERT_EQ(grid_components(c, mask, 0.02, 1, nullptr, true).size(), 1u);
  EXPECT_EQ(grid_components(c, mask, 0.02, 1, nullptr, true)[0].size(), 16u);
  // The same hole, the parts 2.5 cm apart in depth: two.
  for (int u = 9; u < 20; ++u) c.points[u][2] = 0.525f;
  EXPECT_EQ(grid_components(c, mask, 0.02, 1, nullptr, true).size(), 2u);
  // A pixel with depth outside the mask in the run (the table): two.
  PointCloud t = row(20);
  hole(t, 5, 8);
  std::vector<std::uint8_t> tmask(20, 0);
  for (int i : t.valid) tmask[i] = i != 8;
  EXPECT_EQ(grid_components(t, tmask, 0.02, 1, nullptr, true).size(), 2u);
  // A run of 12 pixels: longer than max_gap spans (10 px), two.
  PointCloud l = row(30);
  hole(l, 5, 17);
  std::vector<std::uint8_t> lmask(30, 0);
  for (int i : l.valid) lmask[i] = 1;
  EXPECT_EQ(grid_components(l, lmask, 0.02, 1, nullptr, true).size(), 2u);
}

// Renders a noise-free scene with the simulator and runs the tabletop analysis.
// A bowl (a ring of wall around a hollow) on a table, seen from 50 cm straight
// above by a 320x240 camera (f = 300 px), with a rod leaning against its inner
// wall that rises above the rim (a spoon): ray-cast analytically, 1 mm depth
// noise. The rim is a
// wide horizontal "top face" with something standing on it, so the stacked-
// support rule used to take the bowl for a tray and report only the rod.
DepthFrame bowl_frame(std::uint64_t seed) {
  const int w = 320, h = 240;
  const double f = 300, table = 0.5;
  const double cx0 = 0.06, cy0 = 0.03;                     // bowl axis (x, y); camera at the origin
  const double r_out = 0.065, r_in = 0.06, rim = table - 0.06, bottom = table - 0.01;
  const double rod_r = 0.015, rod_top = rim - 0.04;        // the rod: against the inner wall
  const double rx0 = cx0 - (r_in - rod_r), ry0 = cy0;
  DepthFrame out;
  out.camera = {w, h, f, f, 0.5 * (w - 1), 0.5 * (h - 1), 0.05, 5.0, {}};
  out.depth.assign(static_cast<std::size_t>(w) * h, 0.0f);
  out.flags.assign(out.depth.size(), kPixelValid);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, 0.001);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const double dx = (u - out.camera.cx) / f, dy = (v - out.camera.cy) / f;  // ray (dx, dy, 1) t: z = t
      double z = table;
      auto radius = [&](double t, double ax, double ay) { return std::hypot(dx * t - ax, dy * t - ay); };
      auto consider = [&](double t, double zlo, double zhi) {
        if (t > 0 && t >= zlo && t <= zhi) z = std::min(z, t);
      };
      // Vertical cylinder of radius r about the axis (ax, ay): both crossings.
      auto cylinder = [&](double ax, double ay, double r, double zlo, double zhi) {
        const double a = dx * dx + dy * dy, b = -2 * (dx * ax + dy * ay), c = ax * ax + ay * ay - r * r;
        const double disc = b * b - 4 * a * c;
        if (a <= 0 || disc < 0) return;
        for (double sgn : {-1.0, 1.0}) consider((-b + sgn * std::sqrt(disc)) / (2 * a), zlo, zhi);
      };
      if (const double r = radius(rim, cx0, cy0); r >= r_in && r <= r_out) consider(rim, rim, rim);
      if (radius(bottom, cx0, cy0) < r_in) consider(bottom, bottom, bottom);
      if (radius(rod_top, rx0, ry0) < rod_r) consider(rod_top, rod_top, rod_top);
      cylinder(cx0, cy0, r_out, rim, table);
      cylinder(cx0, cy0, r_in, rim, bottom);
      cylinder(rx0, ry0, rod_r, rod_top, bottom);
      out.depth[static_cast<std::size_t>(v) * w + u] = static_cast<float>(z + g(rng));
    }
  return out;
}

TEST(ObjectsOnPlane, ABowlIsAnObjectNotASupportForWhatStandsInIt) {
  const PointCloud c = cloud_from_depth(bowl_frame(11), kNoCrop);
  const PlaneEstimate plane = ransac_plane(c, {});
  ASSERT_TRUE(plane.found);
  ASSERT_NEAR(std::abs(plane.normal[2]), 1.0, 1e-3);  // the table
  const Objects objs = objects_on_plane(c, plane, {});
  ASSERT_EQ(objs.objects.size(), 1u);
  const auto& bowl = objs.objects[0];
  // The whole bowl, with the rod in it: 13 cm across.
  EXPECT_NEAR(bowl.extent[0], 0.13, 0.01);
  EXPECT_LT(std::hypot(bowl.centroid[0] - 0.06, bowl.centroid[1] - 0.03), 0.015);
  // Without the surface test the rim ring is taken for a tray and the rod
  // (3 cm across, its axis at x = 1.5 cm) is all that is reported.
  PlaneObjectsOptions ring_is_a_support;
  ring_is_a_support.stack_min_coverage = 0;
  const Objects wrong = objects_on_plane(c, plane, ring_is_a_support);
  ASSERT_EQ(wrong.objects.size(), 1u);
  EXPECT_LT(wrong.objects[0].extent[0], 0.06);
  EXPECT_LT(std::hypot(wrong.objects[0].centroid[0] - 0.015, wrong.objects[0].centroid[1] - 0.03), 0.015);
}

// The smallest object is an area, not a point count: the same 1.5 x 1.5 cm
// chip is dropped by a 640x480 and a 160x120 camera alike (it is 5.3 px across
// at 160x120 and 21 px at 640x480), a 3 x 3 cm block by neither.
TEST(ObjectsOnPlane, MinimumObjectSizeIsAnAreaWhateverTheResolution) {
  for (const auto& [w, f] : std::vector<std::pair<int, double>>{{160, 80.0}, {640, 320.0}}) {
    const int h = w * 3 / 4;
    for (const double size : {0.015, 0.03}) {
      DepthFrame d;
      d.camera = {w, h, f, f, 0.5 * (w - 1), 0.5 * (h - 1), 0.05, 5.0, {}};
      d.depth.assign(static_cast<std::size_t>(w) * h, 0.4f);
      d.flags.assign(d.depth.size(), kPixelValid);
      for (int v = 0; v < h; ++v)
        for (int u = 0; u < w; ++u) {
          const double x = (u - d.camera.cx) / f * 0.38, y = (v - d.camera.cy) / f * 0.38;
          if (std::abs(x - 0.05) < size / 2 && std::abs(y) < size / 2) d.depth[static_cast<std::size_t>(v) * w + u] = 0.38f;
        }
      const PointCloud c = cloud_from_depth(d, kNoCrop);
      const PlaneEstimate plane = ransac_plane(c, {});
      ASSERT_TRUE(plane.found);
      PlaneObjectsOptions o;
      o.min_points = 1;  // the area alone decides
      EXPECT_EQ(objects_on_plane(c, plane, o).objects.size(), size < 0.02 ? 0u : 1u) << w << " px, " << size << " m";
    }
  }
}

// The plane's hull is the support's own pieces: a coplanar scrap far off
// (the floor a tote stands on, seen past its wall) would stretch it over a
// raised surface between them, which then read as an object.
TEST(ObjectsOnPlane, ACoplanarScrapDoesNotStretchTheHull) {
  DepthFrame d;
  d.camera = {160, 120, 80.0, 80.0, 79.5, 59.5, 0.05, 5.0, {}};
  d.depth.assign(160 * 120, 0.0f);
  d.flags.assign(d.depth.size(), kPixelValid);
  for (int v = 0; v < 120; ++v)
    for (int u = 0; u < 140; ++u)
      if (u < 95 || u >= 100) d.depth[v * 160 + u] = u < 95 ? 0.6f : 0.55f;  // support, a raised surface
  for (int v = 50; v < 60; ++v)
    for (int u = 150; u < 160; ++u) d.depth[v * 160 + u] = 0.6f;  // 100 px in line with the support: 0.9 %
  const PointCloud c = cloud_from_depth(d, kNoCrop);
  const PlaneEstimate plane = ransac_plane(c, {});
  ASSERT_TRUE(plane.found);
  ASSERT_EQ(plane.inliers, 95u * 120u + 100u);
  PlaneObjectsOptions o;
  EXPECT_TRUE(objects_on_plane(c, plane, o).objects.empty());
  o.hull_min_share = 0.005;  // the scrap counts: the raised surface is inside the hull
  EXPECT_EQ(objects_on_plane(c, plane, o).objects.size(), 1u);
  o.hull_min_share = 0;
  EXPECT_EQ(objects_on_plane(c, plane, o).objects.size(), 1u);
}

TEST(ObjectsOnPlane, BoxOnATableGraspPointsWithinAPixel) {
  using namespace graspflow::sources;
  Scene s;
  s.primitives.push_back({Shape::kPlane, Eigen::Matrix3d::Identity(), Vector3d::Zero(),
                          Vector3d::Zero(), -1, false, "table"});
  const Eigen::Matrix3d yaw = Eigen::AngleAxisd(0.4, Vector3d::UnitZ()).toRotationMatrix();
  s.primitives.push_back({Shape::kBox, yaw, {0, 0, 0.03}, {0.04, 0.08, 0.03}, 0, false, "box"});
  s.objects.push_back({"box", {0, 0, 0.03}, yaw, {0.04, 0.08, 0.03}, Vector3d::UnitZ(), -1});
  s.trajectory.from = s.trajectory.to = {0.0, -0.25, 0.4};
  s.trajectory.tremor_mm = 0;
  CameraModel cam;
  cam.noise.enabled = false;
  const Simulator sim(s, cam, 1);
  const SimFrame f = sim.frame(0);
  const PointCloud c = cloud_from_depth(f.depth, kNoCrop);
  const PlaneEstimate plane = ransac_plane(c, {});
  ASSERT_TRUE(plane.found);
  const Objects objs = objects_on_plane(c, plane, {});
  ASSERT_EQ(objs.objects.size(), 1u);
  ASSERT_EQ(f.truth.objects.size(), 1u);
  const auto& est = objs.objects[0];
  const auto& gt = f.truth.objects[0];
  // One pixel at 0.45 m is 0.45 / 80 = 5.6 mm: the box edges are found to a pixel.
  const double err = grasp_error(est.grasp, gt.grasp);
  EXPECT_LT(err, 0.006);
  EXPECT_LT(dist(est.centroid, gt.centroid), 0.006);
  EXPECT_NEAR(est.extent[0], 0.16, 0.012);  // the box's 16 cm side
  EXPECT_EQ(objs.target, 0);
  // Graspable-candidate filters: each drops the box only past its limit.
  PlaneObjectsOptions o;
  o.max_extent = 0.18;
  EXPECT_EQ(objects_on_plane(c, plane, o).objects.size(), 1u);
  o.max_extent = 0.14;
  EXPECT_EQ(objects_on_plane(c, plane, o).objects.size(), 0u);
  o = {};
  const double range = Vector3d(est.centroid[0], est.centroid[1], est.centroid[2]).norm();
  o.max_distance = range + 0.01;
  EXPECT_EQ(objects_on_plane(c, plane, o).objects.size(), 1u);
  o.max_distance = range - 0.01;
  EXPECT_EQ(objects_on_plane(c, plane, o).objects.size(), 0u);
  o = {};
  o.border_margin = 5;  // the box is in the middle of the view
  EXPECT_EQ(objects_on_plane(c, plane, o).objects.size(), 1u);
  o.border_margin = 60;  // every pixel is within 60 px of a 160x120 border
  EXPECT_EQ(objects_on_plane(c, plane, o).objects.size(), 0u);
}

// An eraser (15 x 5 x 2.5 cm) on a book (24 x 17 cm) of the given thickness on
// a table, seen from 40 cm, no noise: the objects found and the eraser's truth.
std::pair<Objects, GroundTruth> eraser_on_book(double book) {
  using namespace graspflow::sources;
  Scene s;
  s.primitives.push_back({Shape::kPlane, Eigen::Matrix3d::Identity(), Vector3d::Zero(),
                          Vector3d::Zero(), -1, false, "table"});
  const Eigen::Matrix3d yaw8 = Eigen::AngleAxisd(0.14, Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d yaw30 = Eigen::AngleAxisd(0.52, Vector3d::UnitZ()).toRotationMatrix();
  s.primitives.push_back({Shape::kBox, yaw8, {0, 0, book / 2}, {0.12, 0.085, book / 2}, -1, false, "book"});
  const Vector3d c(0, 0, book + 0.0125), half(0.075, 0.025, 0.0125);
  s.primitives.push_back({Shape::kBox, yaw30, c, half, 0, false, "eraser"});
  s.objects.push_back({"eraser", c, yaw30, half, Vector3d::UnitZ(), -1});
  s.trajectory.from = s.trajectory.to = {0.0, -0.2, 0.35};
  s.trajectory.tremor_mm = 0;
  CameraModel cam;
  cam.noise.enabled = false;
  const SimFrame f = Simulator(s, cam, 1).frame(0);
  const PointCloud cloud = cloud_from_depth(f.depth, kNoCrop);
  return {objects_on_plane(cloud, ransac_plane(cloud, {}), {}), f.truth};
}

TEST(ObjectsOnPlane, ABookFrom19mmIsAPlaneOfItsOwn) {
  // 2.5 cm: the book is a support and the eraser on it the one object, its
  // grasp points within 6 mm. 1.5 cm: above the table's noise band (1.2 cm)
  // but below the paper's 1.9 cm, book and eraser are one object.
  const auto [thick, truth] = eraser_on_book(0.025);
  ASSERT_EQ(thick.objects.size(), 1u);
  ASSERT_EQ(truth.objects.size(), 1u);
  EXPECT_LT(grasp_error(thick.objects[0].grasp, truth.objects[0].grasp), 0.006);
  EXPECT_NEAR(thick.objects[0].extent[0], 0.15, 0.012);
  const auto [thin, unused] = eraser_on_book(0.015);
  ASSERT_EQ(thin.objects.size(), 1u);
  EXPECT_GT(thin.objects[0].extent[0], 0.2);  // the book's footprint
}

TEST(ObjectsOnPlane, TopFromTheFittedTopFaceNotANoiseQuantile) {
  // A 5 cm box seen from 60 cm above with the camera model's noise (6.5 mm):
  // the 95th height quantile sits ~1.6 std above the top and would put the
  // grasp points ~5 mm high; the fitted top face puts them at half the height.
  using namespace graspflow::sources;
  Scene s;
  s.primitives.push_back({Shape::kPlane, Eigen::Matrix3d::Identity(), Vector3d::Zero(),
                          Vector3d::Zero(), -1, false, "table"});
  s.primitives.push_back({Shape::kBox, Eigen::Matrix3d::Identity(), {0, 0, 0.025}, {0.04, 0.07, 0.025}, -1,
                          false, "box"});
  s.trajectory.from = s.trajectory.to = {0.0, -0.1, 0.6};
  s.trajectory.tremor_mm = 0;
  const Simulator sim(s, CameraModel{}, 3);
  std::vector<double> height_error_mm;
  for (int f = 0; f < 5; ++f) {
    const PointCloud c = cloud_from_depth(sim.frame(f).depth, kNoCrop);
    const PlaneEstimate plane = ransac_plane(c, {});
    ASSERT_TRUE(plane.found);
    const Objects objs = objects_on_plane(c, plane, {});
    ASSERT_EQ(objs.objects.size(), 1u);
    const Vector3d n(plane.normal[0], plane.normal[1], plane.normal[2]);
    for (const auto& g : objs.objects[0].grasp)
      height_error_mm.push_back(1000 * (n.dot(Vector3d(g[0], g[1], g[2])) + plane.d - 0.025));
  }
  EXPECT_LT(std::abs(median(height_error_mm)), 2.0);
}

// The floor at a door's foot stands out of the door plane into the analysed
// volume: a flat strip whose plane goes on outside it (beside the door, in
// front of the volume). It is a piece of the floor, not an object; the knob is.
TEST(ObjectsOnPlane, TheFloorAtADoorsFootIsNotAnObject) {
  sources::Scene s;
  s.primitives.push_back(bounded_plane({0, 0, 0}, Vector3d::UnitZ(), 0, 0));                // floor
  s.primitives.push_back(bounded_plane({0, 0, 1.0}, -Vector3d::UnitY(), 0.45, 1.0));        // door
  s.primitives.push_back({sources::Shape::kSphere, Eigen::Matrix3d::Identity(), {0, -0.05, 0.9},
                          {0.03, 0.03, 0.03}, -1, false, "knob"});
  const CameraIntrinsics cam{320, 240, 70.0, 70.0, 159.5, 119.5, 0.05, 10.0, {}};  // ~132 x 120 deg
  const Vector3d eye(0, -0.55, 0.9);
  const sources::CameraPose pose{sources::look_at(eye, {0, 0, 0.8}), eye};
  DepthFrame f = rendered_frame(s, cam, pose);
  std::mt19937_64 rng(5);
  std::normal_distribution<float> noise(0.0f, 0.001f);  // a millimetre, as a good camera at 0.5 m
  for (float& z : f.depth)
    if (z > 0) z += noise(rng);
  const PointCloud c = cloud_from_depth(f, kNoCrop);
  RansacOptions ro;
  ro.threshold = 0.005;
  PlaneConstraint door;
  door.axis = pose.rotation.transpose() * Vector3d::UnitY();  // the door's normal, camera frame
  door.axis_tolerance_deg = 5;
  const PlaneEstimate plane = ransac_plane(c, ro, door);
  ASSERT_TRUE(plane.found);
  PlaneObjectsOptions o;
  o.min_height = 0.015;
  o.max_height = 0.15;
  o.min_points = 20;
  o.outer = true;
  const Vector3d knob_c = pose.rotation.transpose() * (Vector3d(0, -0.05, 0.9) - eye);
  auto has_knob = [&](const Objects& objs) {
    for (const auto& obj : objs.objects)
      if ((Vector3d(obj.centroid[0], obj.centroid[1], obj.centroid[2]) - knob_c).norm() < 0.03) return true;
    return false;
  };
  auto longest = [](const Objects& objs) {
    double m = 0;
    for (const auto& obj : objs.objects) m = std::max(m, obj.extent[0]);
    return m;
  };
  const Objects all = objects_on_plane(c, plane, o);
  EXPECT_TRUE(has_knob(all));
  EXPECT_GT(longest(all), 0.5);  // the floor strip along the door's foot
  o.surface_share = 0.8;
  const Objects kept = objects_on_plane(c, plane, o);
  EXPECT_TRUE(has_knob(kept));
  EXPECT_LT(longest(kept), 0.1);
  EXPECT_EQ(kept.objects.size(), 1u);
}

// A rendered scene with 1 mm of seeded depth noise, its most prominent plane
// (a 4 mm band), and how many detected objects lie within r of a world point.
struct NoisyView {
  sources::CameraPose pose;
  PointCloud cloud;
  PlaneEstimate plane;
  NoisyView(const sources::Scene& s, const CameraIntrinsics& cam, const sources::CameraPose& p, std::uint64_t seed)
      : pose(p) {
    DepthFrame f = rendered_frame(s, cam, pose);
    std::mt19937_64 rng(seed);
    std::normal_distribution<float> noise(0.0f, 0.001f);
    for (float& z : f.depth)
      if (z > 0) z += noise(rng);
    cloud = cloud_from_depth(f, kNoCrop);
    RansacOptions ro;
    ro.threshold = 0.004;
    plane = ransac_plane(cloud, ro);
  }
  int near(const Objects& objs, const Vector3d& world, double r = 0.04) const {
    const Vector3d at_cam = pose.rotation.transpose() * (world - pose.position);
    int n = 0;
    for (const auto& obj : objs.objects)
      n += (Vector3d(obj.centroid[0], obj.centroid[1], obj.centroid[2]) - at_cam).norm() < r;
    return n;
  }
};

// A table seen from 45 cm through 4 mm of depth noise (known to the camera,
// 160x120 pixels: the CamBoard's), so RANSAC's band is 10 mm: two mats as
// thick, 20 cm apart, and a box 5 cm tall 2 cm beside one of them. A mat at
// the band crosses it only at its noise's peaks, which break into clusters.
// Joined where the pixels between them stand as high, each mat is one
// object; the box stays one of its own, and the two mats stay two.
TEST(ObjectsOnPlane, ASurfaceAtTheBandIsOneObjectNotItsNoisesPeaks) {
  sources::Scene s;
  s.primitives.push_back(bounded_plane({0, 0, 0}, Vector3d::UnitZ(), 0.35, 0.25));  // table
  auto box = [&](const Vector3d& c, const Vector3d& half, const std::string& name) {
    s.primitives.push_back({sources::Shape::kBox, Eigen::Matrix3d::Identity(), c, half, -1, false, name});
  };
  const Vector3d mat(-0.12, 0, 0.005), other(0.12, 0, 0.005), tall(-0.12, 0.14, 0.025);
  box(mat, {0.08, 0.08, 0.005}, "mat");
  box(other, {0.08, 0.08, 0.005}, "other mat");
  box(tall, {0.03, 0.04, 0.025}, "box");
  const CameraIntrinsics cam{160, 120, 110.0, 110.0, 79.5, 59.5, 0.05, 10.0, {}};
  const Vector3d eye(0, -0.3, 0.35);
  const sources::CameraPose pose{sources::look_at(eye, {0, 0.03, 0}), eye};
  auto near = [&](const Objects& objs, const Vector3d& world, double r) {
    const Vector3d at_cam = pose.rotation.transpose() * (world - pose.position);
    int k = 0;
    for (const auto& obj : objs.objects)
      k += (Vector3d(obj.centroid[0], obj.centroid[1], obj.centroid[2]) - at_cam).norm() < r;
    return k;
  };
  int fragmented = 0;
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    DepthFrame f = rendered_frame(s, cam, pose);
    f.camera.noise.sigma0 = 0.004;
    std::mt19937_64 rng(seed);
    std::normal_distribution<float> noise(0.0f, 0.004f);
    for (float& z : f.depth)
      if (z > 0) z += noise(rng);
    const PointCloud c = cloud_from_depth(f, kNoCrop);
    RansacOptions ro;
    ro.threshold = 0;  // 2.5 sigma
    const PlaneEstimate plane = ransac_plane(c, ro);
    ASSERT_TRUE(plane.found);
    ASSERT_NEAR(plane.band, 0.010, 1e-3);
    PlaneObjectsOptions o;
    o.min_height = 0;  // the band
    const Objects split = objects_on_plane(c, plane, o);
    o.low_join = true;
    const Objects joined = objects_on_plane(c, plane, o);
    // Where a mat broke into pieces (within 12 cm of its centre), they are one.
    for (const Vector3d& m : {mat, other}) {
      const int pieces = near(split, m, 0.12);
      if (pieces < 2) continue;
      ++fragmented;
      EXPECT_EQ(near(joined, m, 0.12), 1) << seed;
      EXPECT_EQ(near(joined, m, 0.04), 1) << seed << ": at the mat's centre";
    }
    EXPECT_EQ(near(joined, tall, 0.03), 1) << seed;
    EXPECT_EQ(near(split, tall, 0.03), 1) << seed;
    EXPECT_EQ(near(joined, {0, 0, 0.005}, 0.06), 0) << seed << ": the two mats apart";
  }
  EXPECT_GE(fragmented, 3) << "the mats' noise peaks broke them into pieces in too few frames to judge";
}
// A tote: a floor with walls 12 cm tall along three of its edges (not joined
// at the corners, as real totes' corners give no depth), a mug and
// a board (a vertical sheet 2 cm thick) standing in it, seen from above with
// a millimetre of depth noise. The walls are vertical sheets along the
// support's edge and go; the board is a sheet with the support all round it,
// the mug no sheet at all: both stay.
TEST(ObjectsOnPlane, ATotesWallsAreNotObjectsWhatStandsInItIs) {
  sources::Scene s;
  s.primitives.push_back(bounded_plane({0, 0, 0}, Vector3d::UnitZ(), 0.2, 0.15));  // tote floor
  auto box = [&](const Vector3d& c, const Vector3d& half, const std::string& name) {
    s.primitives.push_back({sources::Shape::kBox, Eigen::Matrix3d::Identity(), c, half, -1, false, name});
  };
  box({0, 0.154, 0.06}, {0.17, 0.004, 0.06}, "far wall");  // apart at the corners (joined: an L, no sheet)
  box({-0.204, 0, 0.06}, {0.004, 0.12, 0.06}, "left wall");
  box({0.204, 0, 0.06}, {0.004, 0.12, 0.06}, "right wall");
  box({-0.08, 0.03, 0.06}, {0.05, 0.01, 0.06}, "board");
  s.primitives.push_back({sources::Shape::kCylinder, Eigen::Matrix3d::Identity(), {0.08, -0.02, 0.05},
                          {0.04, 0.04, 0.05}, -1, false, "mug"});
  const CameraIntrinsics cam{320, 240, 220.0, 220.0, 159.5, 119.5, 0.05, 10.0, {}};
  const Vector3d eye(0, -0.3, 0.5);
  const NoisyView view(s, cam, {sources::look_at(eye, {0, 0.02, 0}), eye}, 3);
  ASSERT_TRUE(view.plane.found);
  PlaneObjectsOptions o;
  o.min_height = 0.008;
  const Objects all = objects_on_plane(view.cloud, view.plane, o);
  EXPECT_EQ(view.near(all, {0.08, -0.02, 0.05}), 1);
  EXPECT_EQ(view.near(all, {-0.08, 0.03, 0.06}), 1);
  EXPECT_GE(all.objects.size(), 5u) << "the three walls are found as clusters without the rule";
  o.wall_flatness = 0.25;
  const Objects kept = objects_on_plane(view.cloud, view.plane, o);
  EXPECT_EQ(view.near(kept, {0.08, -0.02, 0.05}), 1);
  EXPECT_EQ(view.near(kept, {-0.08, 0.03, 0.06}), 1);
  EXPECT_EQ(kept.objects.size(), 2u);
}

// What goes on out past the support, where the support is not behind it, is
// not an object: the foot of a wall behind a table and an arm reaching in
// from beyond it are dropped; a mug, and a box whose front face lies past the
// support's near edge (the support goes on under it), are kept.
TEST(ObjectsOnPlane, WhatGoesOnPastTheSupportIsNotAnObjectButWhatHangsOverItsNearEdgeIs) {
  sources::Scene s;
  s.primitives.push_back(bounded_plane({0, 0.01, 0}, Vector3d::UnitZ(), 0.2, 0.16));  // under the wall
  auto box = [&](const Vector3d& c, const Vector3d& half, const std::string& name) {
    s.primitives.push_back({sources::Shape::kBox, Eigen::Matrix3d::Identity(), c, half, -1, false, name});
  };
  // A wall at the far edge, narrower than the table (which goes on 2 cm past
  // it on either side): a 45-degree chamfer from y = 0.13 rises 2 cm to its
  // foot at y = 0.15, and it leans out 10 degrees from there, 30 cm up.
  const double deg = std::numbers::pi / 180;
  const Eigen::Matrix3d slope(Eigen::AngleAxisd(45 * deg, Vector3d::UnitX()));
  s.primitives.push_back({sources::Shape::kBox, slope, Vector3d(0, 0.14, 0.01) - slope * Vector3d(0, 0, 0.002),
                          {0.1, 0.0142, 0.002}, -1, false, "chamfer"});
  const Eigen::Matrix3d lean(Eigen::AngleAxisd(-10 * deg, Vector3d::UnitX()));
  s.primitives.push_back({sources::Shape::kBox, lean, Vector3d(0, 0.15, 0.02) + lean * Vector3d(0, 0.01, 0.15),
                          {0.1, 0.01, 0.15}, -1, false, "wall"});
  box({-0.08, -0.16, 0.015}, {0.03, 0.04, 0.015}, "box");  // 5 of its 8 cm past the near edge
  s.primitives.push_back({sources::Shape::kCylinder, Eigen::Matrix3d::Identity(), {0.06, -0.04, 0.05},
                          {0.04, 0.04, 0.05}, -1, false, "mug"});
  const Vector3d arm_from(0.15, 0.08, 0.06), arm_to(0.15, 0.5, 0.25);  // hovering, from beyond the far edge
  s.primitives.push_back({sources::Shape::kCylinder,
                          Eigen::Quaterniond::FromTwoVectors(Vector3d::UnitZ(), arm_to - arm_from).toRotationMatrix(),
                          (arm_from + arm_to) / 2, {0.03, 0.03, (arm_to - arm_from).norm() / 2}, -1, false, "arm"});
  const CameraIntrinsics cam{320, 240, 220.0, 220.0, 159.5, 119.5, 0.05, 10.0, {}};
  const Vector3d eye(0, -0.35, 0.45);
  const NoisyView view(s, cam, {sources::look_at(eye, {0, 0.08, 0}), eye}, 5);
  const PlaneEstimate& plane = view.plane;
  ASSERT_TRUE(plane.found);
  ASSERT_GT((view.pose.rotation * Vector3d(plane.normal[0], plane.normal[1], plane.normal[2])).z(), 0.99)
      << "the table, not the wall";
  PlaneObjectsOptions o;
  o.min_height = 0.008;
  const Objects all = objects_on_plane(view.cloud, plane, o);
  EXPECT_EQ(view.near(all, {0.06, -0.04, 0.05}), 1);
  EXPECT_EQ(view.near(all, {-0.08, -0.14, 0.015}), 1);
  ASSERT_GE(all.objects.size(), 4u) << "the arm's end and the wall's foot are clusters without the rule";
  o.beyond_share = 1.0;
  const Objects kept = objects_on_plane(view.cloud, plane, o);
  EXPECT_EQ(view.near(kept, {0.06, -0.04, 0.05}), 1);
  EXPECT_EQ(view.near(kept, {-0.08, -0.14, 0.015}), 1);
  EXPECT_EQ(kept.objects.size(), 2u);
}

TEST(ObjectsOnPlane, NoPlaneNoObjects) {
  PointCloud c;
  EXPECT_TRUE(objects_on_plane(c, PlaneEstimate{}, {}).objects.empty());
}

// A handle, ray-cast: a floor 25 cm below a level camera (160x120, f 120 px),
// a body standing on it (a pot's side: 12 cm wide, 20 cm tall) and a bar 12 cm
// long, 3 cm wide and 1.5 cm thick sticking out of it 11.5-13 cm up.
struct Box {
  Vector3d lo, hi;
};
PointCloud handle_scene(const std::vector<Box>& boxes) {
  PointCloud c;
  c.width = 160;
  c.height = 120;
  c.camera.width = 160;
  c.camera.height = 120;
  c.camera.fx = c.camera.fy = 120;
  c.camera.cx = 79.5;
  c.camera.cy = 59.5;
  c.points.assign(160 * 120, {NAN, NAN, NAN});
  for (int v = 0; v < 120; ++v)
    for (int u = 0; u < 160; ++u) {
      const Vector3d d((u - 79.5) / 120, (v - 59.5) / 120, 1);
      double best = d.y() > 0 ? 0.25 / d.y() : 1e30;  // the floor, y = 0.25
      if (best > 2.0) best = 1e30;
      for (const Box& b : boxes) {  // slabs
        double t0 = 0, t1 = 1e30;
        for (int k = 0; k < 3; ++k) {
          const double a = (b.lo[k] - 0) / d[k], e = (b.hi[k] - 0) / d[k];
          t0 = std::max(t0, std::min(a, e));
          t1 = std::min(t1, std::max(a, e));
        }
        if (t0 <= t1 && t0 < best) best = t0;
      }
      if (best >= 1e30) continue;
      const Vector3d p = d * best;
      c.points[v * 160 + u] = {static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z())};
      c.valid.push_back(v * 160 + u);
    }
  return c;
}

std::optional<HandleCandidate> handle_in(const std::vector<Box>& boxes) {
  const PointCloud c = handle_scene(boxes);
  PlaneEstimate floor;
  floor.found = true;
  floor.normal = {0, -1, 0};
  floor.d = 0.25;
  floor.orientation = Orientation::kHorizontal;
  floor.band = 0.012;
  floor.inlier_mask.assign(c.points.size(), 0);
  for (int i : c.valid) floor.inlier_mask[i] = std::abs(c.points[i][1] - 0.25f) < 0.012f;
  Gravity g;
  g.known = true;
  g.down = {0, 1, 0};
  return find_handle(c, floor, g, {});
}

// A door 35 cm away, seen face-on by a 320x240 camera (f 200 px) with 4 mm
// of depth noise (known to the camera: the inlier band is 10 mm) and a ToF
// camera's wave-like correlated error (1.5 mm, period 22 deg as the CamBoard
// model's 40 px of 160: 80 px here); with `bar` a
// cabinet pull 12 mm x 16 cm, 7 mm proud, centred on the optical axis.
DepthFrame door_frame(bool bar, std::uint64_t seed) {
  DepthFrame f;
  f.camera = {320, 240, 200.0, 200.0, 159.5, 119.5, 0.05, 2.0, {}};
  f.camera.noise.sigma0 = 0.004;
  f.depth.assign(320 * 240, 0.0f);
  f.flags.assign(320 * 240, kPixelValid);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0, 0.004);
  const double phase = std::uniform_real_distribution<double>(0, 6.28)(rng);
  for (int v = 0; v < 240; ++v)
    for (int u = 0; u < 320; ++u) {
      const double x = (u - 159.5) / 200.0, y = (v - 119.5) / 200.0;
      double z = 0.35;
      if (bar && std::abs(x * 0.343) <= 0.08 && std::abs(y * 0.343) <= 0.006) z = 0.343;
      z += 0.0015 * std::sin(2 * M_PI * (u + 0.5 * v) / 80.0 + phase) + g(rng);
      f.depth[static_cast<std::size_t>(v) * 320 + u] = static_cast<float>(z);
    }
  return f;
}

TEST(Relief, APullInsideTheInlierBandIsFoundOverPatchesAndNoiseIsNot) {
  PlaneObjectsOptions o;  // graphs/modes/doorknob.yaml's segment
  o.min_height = 0, o.max_height = 0.15, o.max_gap = 0.02, o.min_points = 8, o.outer = true;
  o.surface_share = 0.8, o.max_extent = 1.0, o.max_distance = 1.0;
  RansacOptions r;
  r.threshold = 0;  // 2.5 sigma: 10 mm, more than the pull stands out
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const PointCloud c = cloud_from_depth(door_frame(true, seed), kNoCrop);
    const PlaneEstimate door = ransac_plane(c, r);
    ASSERT_TRUE(door.found);
    EXPECT_NEAR(door.band, 0.010, 1e-3);
    o.relief.enabled = false;
    EXPECT_TRUE(objects_on_plane(c, door, o).objects.empty()) << "inside the band: the plane " << seed;
    o.relief.enabled = true;
    const Objects found = objects_on_plane(c, door, o);
    ASSERT_EQ(found.objects.size(), 1u) << seed;
    const DetectedObject& pull = found.objects[0];
    EXPECT_NEAR(pull.centroid[0], 0.0, 0.01);
    EXPECT_NEAR(pull.centroid[1], 0.0, 0.01);
    EXPECT_NEAR(pull.extent[0], 0.16, 0.03);  // along the bar
    EXPECT_LT(pull.extent[1], 0.03);          // across it
    // The relief pixels are the bar's: few outside it.
    const std::vector<std::uint8_t> relief = relief_mask(c, door, o.relief);
    int on = 0, off = 0;
    for (int i : c.valid) {
      if (!relief[static_cast<std::size_t>(i)]) continue;
      const double x = c.points[i][0], y = c.points[i][1];
      (std::abs(x) <= 0.085 && std::abs(y) <= 0.01 ? on : off) += 1;
    }
    EXPECT_GT(on, 400) << seed;  // of ~640 bar pixels
    EXPECT_LT(off, 40) << seed;
  }
  // A flat door, the same noise and wave: nothing, over 10 frames.
  for (std::uint64_t seed = 10; seed < 20; ++seed) {
    const PointCloud c = cloud_from_depth(door_frame(false, seed), kNoCrop);
    const PlaneEstimate door = ransac_plane(c, r);
    ASSERT_TRUE(door.found);
    EXPECT_TRUE(objects_on_plane(c, door, o).objects.empty()) << seed;
  }
}

TEST(Handle, ABarStickingOutOfABodyIsAHandleButNotWhenFreeOrCutByTheImageBorder) {
  const Box body{{-0.16, 0.05, 0.40}, {-0.04, 0.25, 0.52}};
  auto bar = [](double from_x, double to_x) { return Box{{from_x, 0.12, 0.40}, {to_x, 0.135, 0.43}}; };
  const auto found = handle_in({body, bar(-0.04, 0.08)});
  ASSERT_TRUE(found.has_value());
  EXPECT_NEAR(found->centre[0], 0.02, 0.015);
  EXPECT_NEAR(found->centre[1], 0.127, 0.01);
  // Free of the body by 2 cm: it touches nothing (as a box's top above the
  // height cut does), so it is not a handle.
  EXPECT_FALSE(handle_in({body, bar(-0.02, 0.10)}).has_value());
  // Running on out of the view (to u = 169): its length and root are unknown.
  EXPECT_FALSE(handle_in({body, bar(-0.04, 0.30)}).has_value());
}

TEST(Handle, NeitherTheTopOfAPlankStandingOnTheSupportNorABarLongerThanAHandIsAHandle) {
  // 60 cm away, where the floor below the 5 cm cut is in view: a body and a
  // plank 16 cm long and 1 cm thick standing on the floor against it, 8.4 cm
  // tall. Above the cut it is a strip 3.4 cm tall that the opening takes for
  // thin, elongated (4.7) and touching the body at one end, as a handle is;
  // but its lower side runs on down past the cut.
  const Box far_body{{-0.2, 0.05, 0.60}, {-0.06, 0.25, 0.72}};
  EXPECT_FALSE(handle_in({far_body, Box{{-0.06, 0.166, 0.60}, {0.10, 0.25, 0.61}}}).has_value());
  // The same strip held up at its root, 3 cm clear of the cut: a handle.
  EXPECT_TRUE(handle_in({far_body, Box{{-0.06, 0.136, 0.60}, {0.10, 0.17, 0.61}}}).has_value());
  // A bar 30 cm long out of a body: a rail or a rim, not what a hand closes around.
  const Box body{{-0.16, 0.05, 0.40}, {-0.04, 0.25, 0.52}};
  EXPECT_FALSE(handle_in({body, Box{{-0.04, 0.12, 0.40}, {0.26, 0.135, 0.43}}}).has_value());
  EXPECT_TRUE(handle_in({body, Box{{-0.04, 0.12, 0.40}, {0.16, 0.135, 0.43}}}).has_value());  // 20 cm: a pan's
}

TEST(Overlay, DrawsPlaneObjectsBoxesAndGraspPoints) {
  const DepthFrame f = plane_frame(Vector3d(0, -0.5, -1).normalized(), 0.5, 0.0, 1);
  const PointCloud c = cloud_from_depth(f, kNoCrop);
  PlaneEstimate p = ransac_plane(c, {});
  Objects o;
  DetectedObject obj;
  obj.centroid = {0, 0, 0.5};
  obj.axes = {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}};
  obj.extent = {0.1, 0.1, 0.1};
  obj.grasp = {Vec3{-0.05, 0, 0.5}, Vec3{0.05, 0, 0.5}};
  obj.pixels = {50 * 160 + 80};  // off the line between the grasp points
  o.objects.push_back(obj);
  const auto img = sinks::draw_overlay(c, &p, &o, 2);
  ASSERT_EQ(img.width, 320);
  ASSERT_EQ(img.height, 240);  // no caption
  auto px = [&](const sinks::RgbImage& im, int u, int v) {
    const std::size_t i = (static_cast<std::size_t>(v) * im.width + u) * 3;
    return std::array<int, 3>{im.rgb[i], im.rgb[i + 1], im.rgb[i + 2]};
  };
  const auto plane_px = px(img, 10, 10);
  EXPECT_GT(plane_px[0], plane_px[2]);  // red
  const auto obj_px = px(img, 2 * 80, 2 * 50);
  EXPECT_GT(obj_px[2], obj_px[0]);  // blue
  // Grasp point 1 (u = 71.5 in the cloud): a pink square; point 2 (u = 87.5):
  // a yellow ring around it; a pink line between them.
  const int row = static_cast<int>((59.5 + 0.5) * 2);
  const int u1 = static_cast<int>((80.0 * -0.1 + 79.5 + 0.5) * 2), u2 = static_cast<int>((80.0 * 0.1 + 79.5 + 0.5) * 2);
  EXPECT_EQ(px(img, u1, row), (std::array<int, 3>{255, 105, 180}));
  EXPECT_EQ(px(img, u2 + 4, row), (std::array<int, 3>{255, 220, 0}));
  EXPECT_EQ(px(img, (u1 + u2) / 2, row), (std::array<int, 3>{255, 105, 180}));
  // With a caption: a band below the image with the frame and mode in white.
  o.target = 0;
  const sinks::OverlayCaption cap{12, "tabletop", 0.97};
  const auto captioned = sinks::draw_overlay(c, &p, &o, 2, &cap);
  ASSERT_EQ(captioned.height, 240 + 32);
  int white = 0;
  for (int v = 240; v < 240 + 16; ++v)
    for (int u = 0; u < 320; ++u) white += px(captioned, u, v) == std::array<int, 3>{255, 255, 255};
  EXPECT_GT(white, 100) << "the caption's first line";
  // The image above the band is the same drawing but for the target's box.
  int differ = 0;
  for (int v = 0; v < 240; ++v)
    for (int u = 0; u < 320; ++u) differ += px(captioned, u, v) != px(img, u, v);
  EXPECT_GT(differ, 0);
  EXPECT_LT(differ, 2000);
}

TEST(Overlay, TextIsDrawnGlyphByGlyph) {
  sinks::RgbImage img;
  img.width = 40;
  img.height = 10;
  img.rgb.assign(40 * 10 * 3, 0);
  const int end = sinks::draw_text(img, 0, 0, "10", 1, {255, 255, 255});
  EXPECT_EQ(end, 8);  // 4 pixels a character
  auto on = [&](int u, int v) { return img.rgb[(static_cast<std::size_t>(v) * 40 + u) * 3] == 255; };
  // '1': .#. / ##. / .#. / .#. / ###; '0': a ring.
  EXPECT_FALSE(on(0, 0));
  EXPECT_TRUE(on(1, 0));
  EXPECT_TRUE(on(0, 4) && on(1, 4) && on(2, 4));
  EXPECT_TRUE(on(4, 0) && on(6, 0) && on(4, 2) && on(6, 2));
  EXPECT_FALSE(on(5, 2));
  EXPECT_FALSE(on(3, 2));  // the gap between characters
}

// ---------------------------------------------------------------- graphs

struct ModeRun {
  std::vector<std::string> modes;
  std::vector<double> grasp_err_mm;  ///< per matched ground-truth object
  double recall = 0.0;               ///< ground-truth objects matched / all
  double intent = -1.0;              ///< target right within 30 cm of the true one (-1: not scored)
  double precision = -1.0;           ///< detections on a real thing / all
};

// Records `frames` of a scene, runs the paper graph on the recording, and
// evaluates it (eval::Evaluator: each ground-truth object matched to the
// nearest estimate within 5 cm).
ModeRun run_paper_on(const std::string& scene, int every, std::uint64_t seed, const std::string& camera = "") {
  const auto dir = temp_path("graspflow_paper_" + scene + camera);
  fs::remove_all(dir);
  sources::RecordOptions rec;
  rec.scene = kConfigs + "/scenes/" + scene + ".yaml";
  if (!camera.empty()) rec.camera = kConfigs + "/cameras/" + camera + ".yaml";
  rec.out_dir = dir.string();
  rec.every = every;
  rec.seed = seed;
  sources::record_sequence(rec);
  LoadOptions load;
  load.source_type = "tum_source";
  load.source_params_yaml = "{path: '" + dir.string() + "'}";
  load.overrides = {Override::parse("results.path=" + (dir / "r.jsonl").string()),
                    Override::parse("overlay.dir=" + (dir / "overlay").string())};
  ModeRun out;
  eval::Evaluator evaluator(scene);
  RunOptions options;
  options.on_frame_values = [&](const FrameRecord& r, const FrameValues& v) {
    out.modes.push_back(r.mode);
    evaluator.add(r, v.get<Objects>("gate/objects"), v.get<GroundTruth>("source/truth"));
  };
  Graph::load(kPaper, load).run(options);
  const auto report = evaluator.finish();
  out.grasp_err_mm = report.grasp_error_mm;
  out.recall = report.recall();
  out.intent = report.intent();
  out.precision = report.precision();
  return out;
}


TEST(PaperGraph, TabletopOnTheEraserApproach) {
  // The paper's Fig. 7 experiment, every 5th of 120 frames from 80 to 20 cm: every
  // frame tabletop, grasp points within the 5 mm (median; ours measured
  // 2.6 mm on all 120 frames, 5.4 mm before the top came from the fitted top face).
  const ModeRun r = run_paper_on("eraser_topdown", 5, 4);
  ASSERT_EQ(r.modes.size(), 24u);
  for (const auto& m : r.modes) EXPECT_EQ(m, "tabletop");
  ASSERT_GE(r.grasp_err_mm.size(), 20u);
  EXPECT_LT(median(r.grasp_err_mm), 5.0);
}

TEST(PaperGraph, TabletopOnACrowdedTable) {
  // Every 10th of 120 frames (seed 5): measured recall 93 %, grasp error median
  // 19.1 mm (the whole sequence, docs/results.md: 97 %, 17.7 mm; round objects
  // are seen from the front only, their centres ~2 cm near).
  const ModeRun r = run_paper_on("crowded_table", 10, 5);
  ASSERT_EQ(r.modes.size(), 12u);
  for (const auto& m : r.modes) EXPECT_EQ(m, "tabletop");
  EXPECT_GE(r.recall, 0.9);
  ASSERT_GE(r.grasp_err_mm.size(), 20u);
  EXPECT_LT(median(r.grasp_err_mm), 25.0);
}

TEST(PaperGraph, DoorknobOnALever) {
  // Lever grasped top and bottom; measured 3.6 mm median on 120 frames.
  const ModeRun r = run_paper_on("door_lever", 8, 6);
  ASSERT_EQ(r.modes.size(), 15u);
  for (const auto& m : r.modes) EXPECT_EQ(m, "doorknob");
  ASSERT_GE(r.grasp_err_mm.size(), 8u);
  EXPECT_LT(median(r.grasp_err_mm), 7.0);
}

TEST(PaperGraph, DoorknobOnARoundKnob) {
  // Every 8th of 120 frames (seed 7): measured recall 67 % (the knob is missed
  // in the farthest frames: few points), grasp error median 9.4 mm.
  const ModeRun r = run_paper_on("door_knob", 8, 7);
  ASSERT_EQ(r.modes.size(), 15u);
  for (const auto& m : r.modes) EXPECT_EQ(m, "doorknob");
  EXPECT_GE(r.recall, 0.6);
  ASSERT_GE(r.grasp_err_mm.size(), 9u);
  EXPECT_LT(median(r.grasp_err_mm), 15.0);  // measured 9.4 mm median on 120 frames
}

TEST(PaperGraph, PotHandleThroughAStereoCameraWithShinyHoles) {
  // The same reach through the RealSense D435 model: half the steel pot's
  // pixels have no depth (shiny), which the handle test's opening used to eat
  // with the pot's body (then every frame's "thin part" was the whole pot).
  // Holes count as unknown: measured 13 of 20 frames pot_handle, recall 60 %
  // (before: 2 frames, 10 %; the rest is the counter: tabletop).
  const ModeRun r = run_paper_on("pot_handle", 6, 8, "realsense_d435");
  ASSERT_EQ(r.modes.size(), 20u);
  int pot = 0;
  for (const auto& m : r.modes) pot += m == "pot_handle";
  EXPECT_GE(pot, 10);
  EXPECT_GE(r.recall, 0.5);
}

TEST(PaperGraph, APotHandleGoneInsideTheNearLimitKeepsItsMode) {
  // The last 30 cm of the reach through the phone's LiDAR model, whose near
  // limit is 20 cm: the pot's body, then the handle, go inside it from about
  // frame 25 of 60 on, and the camera sees only the counter. The gate
  // follows the handle's evidence as it comes nearer (ModeRule::clearance):
  // what the hand goes for went out of sight by coming close, which is no
  // evidence against pot_handle, and the counter does not take over for the
  // blind hold (3 s). Measured: 60 of 60 frames pot_handle (before: 26; the
  // rest tabletop); the frames without the handle in view give no object.
  const ModeRun r = run_paper_on("pot_handle", 2, 3, "phone_lidar");
  ASSERT_EQ(r.modes.size(), 60u);
  int pot = 0;
  for (const auto& m : r.modes) pot += m == "pot_handle";
  EXPECT_GE(pot, 57);
  EXPECT_LE(r.recall, 0.6);  // ~25 frames with the handle in view
  EXPECT_GE(r.recall, 0.3);
}

TEST(PaperGraph, PotHandleOnTheFinalReach) {
  // The last 30 cm of a reach for a pot handle over a counter's edge. Measured
  // on all 120 frames (seed 2): 97.5 % pot_handle (2 none, 1 doorknob: the pot's
  // side); seeds 3, 5, 7: 92-97 %; grasp error median 17.2 mm (the handle's
  // centre is seen ~14 mm too near: only its front is visible). Every 6th frame.
  const ModeRun r = run_paper_on("pot_handle", 6, 8);
  ASSERT_EQ(r.modes.size(), 20u);
  int pot = 0;
  for (const auto& m : r.modes) pot += m == "pot_handle";
  EXPECT_GE(pot, 18);
  ASSERT_GE(r.grasp_err_mm.size(), 15u);
  EXPECT_LT(median(r.grasp_err_mm), 22.0);
}

TEST(PaperGraph, PotHandleOnACounterWinsOverTheCounter) {
  // The counter is the prominent plane (the paper's rule: tabletop on every
  // frame); the gate's policy confidence lets the handle straight ahead win.
  // Measured on all 60 frames: 65 % pot_handle in the paper suite, 78 % with seed 9,
  // the rest tabletop; grasp error median 13.0 mm. The misses are mostly in
  // the last third (17-22 cm away), where the handle seen from above measures
  // 10 x 4 cm, just under the rule's elongation of 2.5. Every 3rd frame:
  // 11 of these 20 (the paper's rule: 0).
  const ModeRun r = run_paper_on("pot_on_counter", 3, 9);
  ASSERT_EQ(r.modes.size(), 20u);
  int pot = 0, other = 0;
  for (const auto& m : r.modes) {
    pot += m == "pot_handle";
    other += m != "pot_handle" && m != "tabletop";
  }
  EXPECT_GE(pot, 11);
  EXPECT_EQ(other, 0);
  ASSERT_GE(r.grasp_err_mm.size(), 10u);
  EXPECT_LT(median(r.grasp_err_mm), 20.0);
}

TEST(PaperGraph, PotOnACounterThroughAWideCamera) {
  // The Azure Kinect's 120 deg view: the handle is a small share of the image
  // (0.4 % of the valid points), and the rule's old min_fraction (1 % of them)
  // rejected it on every frame. Size is min_points and min_share (among what
  // stands above the counter), which do not depend on the field of view.
  // Measured every 3rd frame: 14 of 20 pot_handle (before: 0), the rest tabletop.
  const ModeRun r = run_paper_on("pot_on_counter", 3, 9, "azure_kinect_wfov");
  ASSERT_EQ(r.modes.size(), 20u);
  int pot = 0;
  for (const auto& m : r.modes) pot += m == "pot_handle";
  EXPECT_GE(pot, 10);
}

// What is thin above a table is not a handle unless it sticks out of a
// body, clear of the height cut: an eraser's top lying at the cut (5 cm up,
// on a book) breaks into noisy speckle through the phone's LiDAR, and the
// opening shaves thin slivers off ragged edges through the Kinect. Measured
// before (every 2nd frame): 5 of 45 book frames (phone) and 3 of 60 desk
// frames (Kinect) pot_handle. Each test fails with its check off (every 4th
// frame still shows the phone's speckle; the Kinect's slivers need every 2nd).
void expect_no_pot_handle(const std::string& scene, const std::string& camera, int every) {
  const ModeRun r = run_paper_on(scene, every, 1, camera);
  ASSERT_GE(r.modes.size(), 20u);
  for (std::size_t k = 0; k < r.modes.size(); ++k)
    EXPECT_NE(r.modes[k], "pot_handle") << scene << " @ " << camera << ", frame " << every * static_cast<int>(k);
}

TEST(PaperGraph, NoPotHandleOnABookThroughAPhone) { expect_no_pot_handle("book_on_table", "phone_lidar", 4); }
TEST(PaperGraph, NoPotHandleOnADeskThroughAKinect) { expect_no_pot_handle("table_objects", "kinect_v1", 2); }

TEST(PaperGraph, TheFloorBeforeADoorIsNoHandleThroughAWideCamera) {
  // The Azure Kinect's 120 deg view sees the floor in front of the door as a
  // strip 2-2.6 m long and 1 cm thick inside the analysed 15 cm; nothing a
  // hand grasps on a door is longer than the door is wide (doorknob module
  // max_extent 1 m). Measured every 2nd frame, seed 1: precision 69.2 ->
  // 88.5 % (the sensors suite's seed: 75.0 -> 98.2 %); the rest are small
  // fragments (20-30 points) where the door meets the floor.
  const ModeRun r = run_paper_on("door_lever", 2, 1, "azure_kinect_wfov");
  for (const auto& m : r.modes) EXPECT_EQ(m, "doorknob");
  EXPECT_GE(r.precision, 0.85);
  EXPECT_GE(r.recall, 0.8);
}

TEST(PaperGraph, AShelfsUpperBoardHoldsNoObjectItsOwnLipThroughAWideCamera) {
  // The Azure Kinect's 120 deg view below the shelf's upper board sees its
  // underside and front as a support edge-on at the wall; the depth noise
  // lifts a sliver of its front's top edge over its top all along it (75 cm
  // long, 7-9 mm tall), which stood on it as an object and made it the
  // support, not the board the jar and the can stand on. Measured every 2nd
  // frame, seed 3 (the sensors suite's): recall 51.1 -> 75.6 %, precision
  // 68.7 -> 85.0 %.
  const ModeRun r = run_paper_on("shelf", 2, 3, "azure_kinect_wfov");
  EXPECT_GE(r.recall, 0.7);
  EXPECT_GE(r.precision, 0.8);
}

TEST(PaperGraph, TheTargetIsTheObjectTheHandGoesFor) {
  // The hand passes one box and takes the other while the camera looks
  // between them: the nearest to the optical axis is the passed one on every
  // frame of the last 30 cm (intent 0 %); the one the hand closes in on is
  // the taken one. Measured on all 90 frames, seeds 1-4: 100, 96.7, 100,
  // 100 % of the 30 frames within 30 cm. Every frame of seed 5 here.
  const ModeRun r = run_paper_on("pass_and_take", 1, 5);
  ASSERT_EQ(r.modes.size(), 90u);
  EXPECT_GE(r.intent, 0.9);
}

TEST(PaperGraph, RealFramesAreTabletopWithTheirObjects) {
  // README of the data: four objects in the milk scene, one cut by the image
  // border, and two in the laptop frames. The cut one (a bottle 0.4 m away, under
  // the Kinect's minimum range) has no depth: 86 % of its image region is NaN, so
  // three can be seen. Chair casters, a cart and a big carton in the background
  // are dropped as not graspable (graphs/paper_real.yaml sets: <= 40 cm,
  // within 1.3 m, not cut by the depth's border).
  struct Frame {
    std::string file, gravity;
    std::size_t objects;
  };
  const std::vector<Frame> frames = {
      {"milk_cartoon_all_small_clorox.pcd", "[-0.0019, 0.8213, 0.5705]", 3},
      {"frame_20121214T142255.814212.pcd", "[-0.0693, 0.6900, 0.7205]", 2},
      {"frame_20121214T142256.068683.pcd", "[-0.0713, 0.6954, 0.7150]", 2},
      {"frame_20121214T142256.332395.pcd", "[-0.0748, 0.6884, 0.7215]", 2}};
  for (const auto& [file, gravity, expected] : frames) {
    LoadOptions load;
    load.source_type = "pcd_source";
    load.source_params_yaml = "{path: '" GRASPFLOW_TEST_DATA_DIR "/real/" + file + "'}";
    const auto out = temp_path("graspflow_real");
    load.overrides = {Override::parse("source.gravity=" + gravity),
                      Override::parse("results.path=" + (out / "r.jsonl").string()),
                      Override::parse("overlay.dir=" + (out / "overlay").string())};
    std::vector<FrameRecord> records;
    RunOptions options;
    std::size_t objects = 0;
    options.on_frame_values = [&](const FrameRecord& r, const FrameValues& v) {
      records.push_back(r);
      if (const Objects* o = v.get<Objects>("gate/objects")) objects = o->objects.size();
    };
    Graph::load(GRASPFLOW_SOURCE_DIR "/graphs/paper_real.yaml", load).run(options);
    ASSERT_EQ(records.size(), 1u) << file;
    EXPECT_EQ(records[0].mode, "tabletop") << file;
    EXPECT_EQ(records[0].outcome, Outcome::kProcessed) << file;
    EXPECT_EQ(objects, expected) << file;
  }
}

TEST(PaperGraph, AllInvalidFramesAreGatedNotCrashed) {
  // A camera looking at nothing within range: every pixel invalid.
  const auto dir = temp_path("graspflow_paper_invalid");
  fs::remove_all(dir);
  fs::create_directories(dir / "depth");
  std::string depth_txt;
  for (int i = 0; i < 3; ++i) {
    DepthFrame f;
    f.camera = {160, 120, 80, 88.95, 79.5, 59.5, 0.05, 1.0, {}};
    f.depth.assign(160 * 120, 0.0f);
    if (i == 2)
      for (auto& z : f.depth) z = std::nanf("");
    depth_txt += sources::write_tum_depth(dir.string(), i, i * 0.1, f, 5000) + "\n";
  }
  std::ofstream(dir / "depth.txt") << depth_txt;
  std::ofstream(dir / "camera.yaml") << sources::format_tum_camera({160, 120, 80, 88.95, 79.5, 59.5, 0.05, 1.0, {}},
                                                                   5000, {1, 0, 0, 0, 1, 0, 0, 0, 1}, 60);
  LoadOptions load;
  load.source_type = "tum_source";
  load.source_params_yaml = "{path: '" + dir.string() + "'}";
  load.overrides = {Override::parse("results.path=" + (dir / "r.jsonl").string()),
                    Override::parse("overlay.dir=" + (dir / "overlay").string())};
  std::vector<FrameRecord> records;
  RunOptions options;
  options.on_frame = [&](const FrameRecord& r) { records.push_back(r); };
  Graph::load(kPaper, load).run(options);
  ASSERT_EQ(records.size(), 3u);
  for (const auto& r : records) {
    EXPECT_EQ(r.outcome, Outcome::kGated);
    EXPECT_EQ(r.mode, "none");
  }
}

}  // namespace
}  // namespace graspflow::test
