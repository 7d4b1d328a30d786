// Sources: simulator geometry against analytic depth, the noise model, the
// accelerometer, ground truth, record -> read round trip, every bad-input
// case, and the real PCD frames.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <set>
#include <fstream>
#include <numeric>
#include <random>

#include "support/temp_path.h"
#include "graspflow/testing.h"
#include "io/camera_model.h"
#include "io/pcd_frame.h"
#include "io/png16.h"
#include "builtin/result_sinks.h"
#include "sim/record.h"
#include "sim/simulator.h"
#include "io/tum_sequence.h"
#include "io/data_path.h"
#include "support/graph_harness.h"

namespace graspflow::test {
namespace {

// Pixels with a depth (metres > 0).
std::size_t valid_pixels(const DepthFrame& f) {
  std::size_t n = 0;
  for (float d : f.depth) n += d > 0.0f;
  return n;
}

using ::testing::HasSubstr;
using namespace graspflow::sources;
using Eigen::Vector3d;
namespace fs = std::filesystem;

const std::string kConfigs = GRASPFLOW_SOURCE_DIR "/configs";
const std::string kReal = GRASPFLOW_TEST_DATA_DIR "/real";

fs::path fresh_dir(const std::string& name) { return graspflow::test::fresh_temp_dir("graspflow_src_" + name); }

Scene plane_scene(double height_of_camera) {
  Scene s;
  s.primitives.push_back({Shape::kPlane, Eigen::Matrix3d::Identity(), Vector3d::Zero(),
                          Vector3d::Zero(), -1, false, "floor"});
  s.trajectory.from = s.trajectory.to = {0, 0, height_of_camera};
  s.trajectory.look_at = {0, 0, 0};
  s.trajectory.tremor_mm = 0;
  s.frames = 5;
  return s;
}

CameraPose looking_down(double h) {
  return {look_at({0, 0, h}, {0, 0, 0}), {0, 0, h}};
}

// ---------------------------------------------------------------- geometry

TEST(Simulator, PlaneParallelToTheImageHasConstantDepth) {
  const CameraModel cam;  // CamBoard-Nano-like defaults
  const IdealRender r = render_ideal(plane_scene(0.5), cam.intrinsics, looking_down(0.5));
  ASSERT_EQ(r.depth.size(), 160u * 120u);
  for (double z : r.depth) ASSERT_NEAR(z, 0.5, 1e-9);
}

TEST(Simulator, TiltedPlaneMatchesAnalyticDepth) {
  // Camera at 0.6 m looking straight down at a plane tilted 20 deg about world x.
  Scene s = plane_scene(0.6);
  s.primitives[0].rotation =
      Eigen::AngleAxisd(20 * M_PI / 180, Vector3d::UnitX()).toRotationMatrix();
  const CameraModel cam;
  const CameraPose pose = looking_down(0.6);
  const IdealRender r = render_ideal(s, cam.intrinsics, pose);
  const Vector3d n = s.primitives[0].rotation.col(2);
  const CameraIntrinsics& k = cam.intrinsics;
  for (int v = 0; v < k.height; v += 7) {
    for (int u = 0; u < k.width; u += 7) {
      const Vector3d ray_c((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1.0);  // z = 1
      const Vector3d ray_w = pose.rotation * ray_c;
      const double z = -n.dot(pose.position) / n.dot(ray_w);  // plane through the origin
      ASSERT_NEAR(r.depth[v * k.width + u], z, 1e-9) << u << "," << v;
    }
  }
}

TEST(Simulator, BoxEdgeSeparatesTopFromTable) {
  Scene s = plane_scene(0.5);
  s.primitives.push_back({Shape::kBox, Eigen::Matrix3d::Identity(), {0, 0, 0.05},
                          {0.05, 0.05, 0.05}, -1, false, "box"});
  const CameraModel cam;
  const CameraPose pose = looking_down(0.5);
  const IdealRender r = render_ideal(s, cam.intrinsics, pose);
  const CameraIntrinsics& k = cam.intrinsics;
  const int v = static_cast<int>(k.cy);  // the row through the centre
  for (int u = 0; u < k.width; ++u) {
    // World x of this pixel on the box top (z depth 0.4): camera x is world x here.
    const Vector3d ray = pose.rotation * Vector3d((u - k.cx) / k.fx, (v - k.cy) / k.fy, 1);
    const double x_top = ray.x() * 0.4, x_table = ray.x() * 0.5;
    const double z = r.depth[v * k.width + u];
    if (std::abs(x_top) < 0.05 - 1e-3) {
      EXPECT_NEAR(z, 0.4, 1e-9) << u;
    } else if (std::abs(x_table) > 0.05 * 0.5 / 0.4 + 1e-3) {
      EXPECT_NEAR(z, 0.5, 1e-9) << u;  // beyond the box's silhouette
    }
  }
}

TEST(Simulator, GroundTruthMeasuresTheShareOfTheSupportHidden) {
  // Straight down from 0.5 m onto a floor: a thin mat 1 cm high covering the
  // middle quarter of the view (half its width, half its height) hides 25 %
  // of the floor, 26 % with the mat's top 1 cm nearer (perspective).
  Scene s = plane_scene(0.5);
  s.support = 0;
  const CameraModel cam;
  const CameraIntrinsics& k = cam.intrinsics;
  const double hw = 0.25 * k.width / k.fx * 0.49, hh = 0.25 * k.height / k.fy * 0.49;  // at the mat's top
  EXPECT_NEAR(Simulator(s, cam, 1).frame(0).truth.support_hidden, 0.0, 1e-9);
  s.primitives.push_back({Shape::kBox, Eigen::Matrix3d::Identity(), {0, 0, 0.005}, {hw, hh, 0.005}, -1,
                          false, "mat"});
  EXPECT_NEAR(Simulator(s, cam, 1).frame(0).truth.support_hidden, 0.25, 0.01);
  s.support = -1;
  EXPECT_DOUBLE_EQ(Simulator(s, cam, 1).frame(0).truth.support_hidden, -1.0);  // not asked for
}

TEST(Simulator, RayPrimitiveIntersections) {
  Hit hit;
  const Primitive sphere{Shape::kSphere, Eigen::Matrix3d::Identity(), {0, 0, 1}, {0.2, 0.2, 0.2}, -1, false, ""};
  ASSERT_TRUE(intersect(sphere, Vector3d::Zero(), Vector3d::UnitZ(), 1e-6, hit));
  EXPECT_NEAR(hit.t, 0.8, 1e-12);
  EXPECT_NEAR(hit.normal.z(), -1.0, 1e-12);
  const Primitive cyl{Shape::kCylinder, Eigen::Matrix3d::Identity(), {0, 0, 1}, {0.1, 0.1, 0.3}, -1, false, ""};
  ASSERT_TRUE(intersect(cyl, Vector3d::Zero(), Vector3d::UnitZ(), 1e-6, hit));
  EXPECT_NEAR(hit.t, 0.7, 1e-12);  // the bottom cap
  ASSERT_TRUE(intersect(cyl, {-1, 0, 1}, Vector3d::UnitX(), 1e-6, hit));
  EXPECT_NEAR(hit.t, 0.9, 1e-12);  // the side
  EXPECT_FALSE(intersect(cyl, {-1, 0, 1.5}, Vector3d::UnitX(), 1e-6, hit));
  Primitive bounded{Shape::kPlane, Eigen::Matrix3d::Identity(), {0, 0, 1}, {0.1, 0.1, 0}, -1, false, ""};
  EXPECT_TRUE(intersect(bounded, {0.05, 0, 0}, Vector3d::UnitZ(), 1e-6, hit));
  EXPECT_FALSE(intersect(bounded, {0.2, 0, 0}, Vector3d::UnitZ(), 1e-6, hit));
}

// ---------------------------------------------------------------- noise

TEST(NoiseModel, StdAt30_60_90cmWithin10PercentOfTheModel) {
  NoiseModel m;
  m.wave_amplitude = 0;  // the Gaussian part alone
  m.far_dropout = 0;
  for (double h : {0.3, 0.6, 0.9}) {
    const Scene s = plane_scene(h);
    const CameraModel cam;
    const IdealRender ideal = render_ideal(s, cam.intrinsics, looking_down(h));
    double sum = 0, sq = 0;
    std::size_t n = 0;
    for (int f = 0; f < 5; ++f) {
      DepthFrame out;
      out.camera = cam.intrinsics;
      Simulator::add_noise(m, s, ideal, 7, f, out);
      for (float z : out.depth) {
        if (z <= 0) continue;
        const double e = z - h;
        sum += e;
        sq += e * e;
        ++n;
      }
    }
    ASSERT_GT(n, 50000u);
    const double mean = sum / static_cast<double>(n);
    const double std = std::sqrt(sq / static_cast<double>(n) - mean * mean);
    EXPECT_NEAR(std, m.std_at(h), 0.1 * m.std_at(h)) << "at " << h << " m";
    EXPECT_NEAR(mean, 0.0, 0.2e-3) << "at " << h << " m";
  }
  EXPECT_NEAR(m.std_at(0.3), 0.005, 1e-12);
  EXPECT_NEAR(m.std_at(0.9), 0.008, 1e-12);
}

TEST(NoiseModel, WaveErrorIsSpatiallyCorrelatedAndBounded) {
  NoiseModel m;
  m.std_at_30cm = m.std_at_90cm = 0;  // the wave alone
  m.far_dropout = 0;
  const Scene s = plane_scene(0.5);
  const CameraModel cam;
  const IdealRender ideal = render_ideal(s, cam.intrinsics, looking_down(0.5));
  DepthFrame out;
  out.camera = cam.intrinsics;
  Simulator::add_noise(m, s, ideal, 7, 3, out);
  double num = 0, den = 0, peak = 0;
  for (int v = 0; v < 120; ++v)
    for (int u = 0; u + 1 < 160; ++u) {
      const double a = out.depth[v * 160 + u] - 0.5, b = out.depth[v * 160 + u + 1] - 0.5;
      num += a * b;
      den += a * a;
      peak = std::max(peak, std::abs(a));
    }
  EXPECT_GT(num / den, 0.9);  // neighbours move together
  EXPECT_LE(peak, m.wave_amplitude + 1e-6);
  EXPECT_GT(peak, 0.5 * m.wave_amplitude);
}

TEST(NoiseModel, InvalidPixelsAreFlagged) {
  NoiseModel m;
  const CameraModel cam;
  // Beyond the camera's 1 m range: every pixel is out of range.
  {
    const Scene s = plane_scene(1.5);
    const IdealRender ideal = render_ideal(s, cam.intrinsics, looking_down(1.5));
    DepthFrame out;
    out.camera = cam.intrinsics;
    Simulator::add_noise(m, s, ideal, 1, 0, out);
    EXPECT_EQ(valid_pixels(out), 0u);
    for (auto f : out.flags) ASSERT_EQ(f, kPixelOutOfRange);
  }
  // A box edge makes flying pixels; a reflective top saturates some pixels.
  {
    Scene s = plane_scene(0.5);
    s.primitives.push_back({Shape::kBox, Eigen::Matrix3d::Identity(), {0, 0, 0.1},
                            {0.05, 0.05, 0.1}, -1, true, "shiny"});
    const IdealRender ideal = render_ideal(s, cam.intrinsics, looking_down(0.5));
    DepthFrame out;
    out.camera = cam.intrinsics;
    Simulator::add_noise(m, s, ideal, 1, 0, out);
    std::size_t flying = 0, saturated = 0, valid_on_box = 0;
    for (std::size_t i = 0; i < out.flags.size(); ++i) {
      flying += out.flags[i] == kPixelFlying;
      saturated += out.flags[i] == kPixelSaturated;
      valid_on_box += ideal.primitive[i] == 1 && out.flags[i] == kPixelValid;
      if (out.flags[i] != kPixelValid) {
        ASSERT_EQ(out.depth[i], 0.0f);
      }
    }
    EXPECT_GT(flying, 20u);
    EXPECT_GT(saturated, 50u);
    EXPECT_GT(valid_on_box, 50u);
  }
}

// ---------------------------------------------------------------- other sensors' artefacts

// A box 10 cm tall on a floor, seen from 0.6 m straight down, no random noise.
struct BoxOnFloor {
  Scene scene = plane_scene(0.6);
  CameraIntrinsics cam;
  CameraPose pose = looking_down(0.6);
  BoxOnFloor() {
    scene.primitives.push_back({Shape::kBox, Eigen::Matrix3d::Identity(), {0, 0, 0.05},
                                {0.05, 0.05, 0.05}, -1, false, "box"});
    cam = CameraModel{}.intrinsics;
  }
  static NoiseModel quiet() {
    NoiseModel m;
    m.sigma0 = 0;  // no Gaussian noise
    m.sigma1 = m.sigma2 = 0;
    m.wave_amplitude = 0;
    m.far_dropout = 0;
    m.flying_flagged = 1;  // the ToF camera's own flying pixels: all flagged, none mixed
    m.flying_threshold = 0.03;
    return m;
  }
  DepthFrame render(const NoiseModel& m) const {
    IdealRender ideal = render_ideal(scene, cam, pose);
    if (m.shadow) mark_shadows(scene, cam, pose, m.baseline, ideal);
    add_geometric_artefacts(m, cam, 1, 0, ideal);
    DepthFrame out;
    out.camera = cam;
    Simulator::add_noise(m, scene, ideal, 1, 0, out);
    return out;
  }
};

TEST(SensorArtefacts, QuadraticNoiseFollowsSigmaTerms) {
  NoiseModel m;
  m.sigma0 = 0.0005;
  m.sigma2 = 0.001425;  // Kinect v1
  EXPECT_NEAR(m.std_at(1.0), 0.0005 + 0.001425, 1e-12);
  EXPECT_NEAR(m.std_at(0.5), 0.0005 + 0.001425 * 0.25, 1e-12);
  EXPECT_NEAR(m.gaussian().at(2.0), m.std_at(2.0), 1e-12);  // perception is told the same model
}

TEST(SensorArtefacts, DisparityStepsQuantizeDepthByZSquared) {
  // A wall at 0.8 m with 2 mm noise: the depths come in the steps a 1/8-pixel
  // disparity makes, z^2 step / (fx baseline).
  NoiseModel m = BoxOnFloor::quiet();
  m.sigma0 = 0.002;
  m.baseline = 0.075;
  m.disparity_step_px = 0.125;
  const Scene s = plane_scene(0.8);
  const CameraModel cam;
  const IdealRender ideal = render_ideal(s, cam.intrinsics, looking_down(0.8));
  DepthFrame out;
  out.camera = cam.intrinsics;
  Simulator::add_noise(m, s, ideal, 3, 0, out);
  const double fb = cam.intrinsics.fx * m.baseline;
  const double step = 0.8 * 0.8 * m.disparity_step_px / fb;
  std::set<float> levels(out.depth.begin(), out.depth.end());
  for (float z : levels) {
    const double d = fb / z / m.disparity_step_px;  // a whole number of steps
    ASSERT_NEAR(d, std::round(d), 1e-3) << z;
  }
  EXPECT_GE(levels.size(), 2u);
  EXPECT_LE(levels.size(), static_cast<std::size_t>(12 * 0.002 / step) + 2);  // +-6 sigma of steps
}

TEST(SensorArtefacts, TheProjectorsShadowHasNoDepthBesideTheBox) {
  const BoxOnFloor b;
  NoiseModel m = BoxOnFloor::quiet();
  m.baseline = 0.075;
  m.shadow = true;
  const DepthFrame out = b.render(m);
  // The shadow is a band on the floor beside the box, on one side only,
  // f B (1/z_top - 1/z_floor) pixels wide.
  const double expected = b.cam.fx * m.baseline * (1 / 0.5 - 1 / 0.6);
  const int v = b.cam.height / 2;
  int run = 0, longest = 0, left = 0, right = 0;
  for (int u = 0; u < b.cam.width; ++u) {
    const bool none = out.flags[v * b.cam.width + u] == kPixelNoReturn;
    run = none ? run + 1 : 0;
    longest = std::max(longest, run);
    if (none) (u < b.cam.width / 2 ? left : right) += 1;
  }
  EXPECT_NEAR(longest, expected, 2.0);
  EXPECT_TRUE(left == 0 || right == 0) << left << " " << right;
  NoiseModel off = BoxOnFloor::quiet();
  const DepthFrame plain = b.render(off);
  for (std::uint8_t f : plain.flags) ASSERT_NE(f, kPixelNoReturn);
}

TEST(SensorArtefacts, EdgeBleedingFattensTheForeground) {
  const BoxOnFloor b;
  NoiseModel m = BoxOnFloor::quiet();
  m.edge_bleed_px = 3;
  const DepthFrame plain = b.render(BoxOnFloor::quiet());
  const DepthFrame bled = b.render(m);
  auto top_pixels = [&](const DepthFrame& f) {
    int n = 0;
    for (int u = 0; u < b.cam.width; ++u) n += std::abs(f.depth[(b.cam.height / 2) * b.cam.width + u] - 0.5f) < 1e-3f;
    return n;
  };
  EXPECT_EQ(top_pixels(bled), top_pixels(plain) + 2 * m.edge_bleed_px);  // 3 px on either side
}

TEST(SensorArtefacts, StreaksRunFromSilhouettesWithMixedDepths) {
  const BoxOnFloor b;
  NoiseModel m = BoxOnFloor::quiet();
  m.streak_rate = 1.0;
  m.streak_length_px = 6;
  const DepthFrame out = b.render(m);
  int mixed = 0;
  for (std::size_t i = 0; i < out.depth.size(); ++i)
    mixed += out.flags[i] == kPixelValid && out.depth[i] > 0.501f && out.depth[i] < 0.599f;
  EXPECT_GT(mixed, 2 * 30);  // both silhouettes of ~30 rows, a few pixels each
  const DepthFrame plain = b.render(BoxOnFloor::quiet());
  int plain_mixed = 0;
  for (std::size_t i = 0; i < plain.depth.size(); ++i)
    plain_mixed += plain.flags[i] == kPixelValid && plain.depth[i] > 0.501f && plain.depth[i] < 0.599f;
  EXPECT_EQ(plain_mixed, 0);
}

TEST(SensorArtefacts, MultipathPushesConcaveCornersAway) {
  const BoxOnFloor b;
  NoiseModel m = BoxOnFloor::quiet();
  m.multipath = 0.004;
  m.multipath_px = 4;
  // Seen from the side, the box's foot meets the floor: a concave corner.
  BoxOnFloor side;
  side.pose = {look_at({0, -0.5, 0.3}, {0, 0, 0.02}), {0, -0.5, 0.3}};
  IdealRender ideal = render_ideal(side.scene, side.cam, side.pose);
  const IdealRender before = ideal;
  add_geometric_artefacts(m, side.cam, 1, 0, ideal);
  double most = 0;
  int moved = 0;
  for (std::size_t i = 0; i < ideal.depth.size(); ++i) {
    const double d = ideal.depth[i] - before.depth[i];
    ASSERT_GE(d, -1e-12);
    ASSERT_LE(d, m.multipath + 1e-12);
    most = std::max(most, d);
    moved += d > 0;
  }
  EXPECT_NEAR(most, m.multipath, 1e-9);
  EXPECT_GT(moved, 20);
  EXPECT_LT(moved, static_cast<int>(ideal.depth.size()) / 10);  // only near the corner
}

TEST(SensorArtefacts, SmoothingAveragesNoiseAndBlursSilhouettes) {
  const BoxOnFloor b;
  NoiseModel m = BoxOnFloor::quiet();
  m.sigma0 = 0.01;
  NoiseModel smooth = m;
  smooth.smoothing_px = 2;
  auto floor_std = [&](const DepthFrame& f) {
    double s2 = 0;
    int n = 0;
    for (int v = 0; v < 20; ++v)  // the image's top rows: floor only
      for (int u = 0; u < b.cam.width; ++u) {
        const double d = f.depth[v * b.cam.width + u] - 0.6;
        s2 += d * d;
        ++n;
      }
    return std::sqrt(s2 / n);
  };
  const double raw = floor_std(b.render(m)), smoothed = floor_std(b.render(smooth));
  EXPECT_NEAR(raw, 0.01, 0.001);
  EXPECT_LT(smoothed, raw / 3.5);  // 25 pixels averaged: ~1/5, correlated
  NoiseModel clean_smooth = BoxOnFloor::quiet();
  clean_smooth.smoothing_px = 2;
  const DepthFrame blurred = b.render(clean_smooth);
  int ramp = 0;
  for (std::size_t i = 0; i < blurred.depth.size(); ++i)
    ramp += blurred.flags[i] == kPixelValid && blurred.depth[i] > 0.505f && blurred.depth[i] < 0.595f;
  EXPECT_GT(ramp, 100);  // the box's outline became a ramp of mixed depths
}

TEST(SensorArtefacts, ACameraFileWithShadowButNoBaselineIsAnError) {
  const auto dir = fresh_dir("shadow_camera");
  std::ofstream(dir / "c.yaml") << "name: c\nwidth: 64\nheight: 48\nnoise: {shadow: true}\n";
  try {
    load_camera((dir / "c.yaml").string());
    ADD_FAILURE() << "accepted";
  } catch (const graspflow::ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("c.yaml:4"));
    EXPECT_THAT(e.what(), HasSubstr("shadow"));
    EXPECT_THAT(e.what(), HasSubstr("needs a baseline"));
  }
}

// ---------------------------------------------------------------- IMU

CameraModel quiet_camera() {
  CameraModel cam = load_camera(kConfigs + "/cameras/camboard_nano.yaml");
  cam.imu.accel_noise_std = cam.imu.accel_bias_std = 0;
  cam.imu.gyro_noise_std = cam.imu.gyro_bias_std = 0;
  return cam;
}

TEST(Simulator, AccelerometerAtRestReads981Up) {
  Scene s = plane_scene(0.5);
  s.trajectory.look_at = {0.2, 0.3, 0};  // an oblique view
  const CameraModel cam = quiet_camera();
  const Simulator sim(s, cam, 3);
  const SimFrame f = sim.frame(2);
  Eigen::Matrix3d r_ci;
  for (int i = 0; i < 9; ++i) r_ci(i / 3, i % 3) = cam.imu.imu_to_camera[i];
  const Vector3d a_i(f.imu.accel[0], f.imu.accel[1], f.imu.accel[2]);
  EXPECT_NEAR(a_i.norm(), 9.81, 1e-3);
  // Rotated into the camera, then into the world: straight up.
  const Vector3d up_w = f.pose.rotation * (r_ci * a_i);
  EXPECT_NEAR(up_w.x(), 0.0, 1e-3);
  EXPECT_NEAR(up_w.y(), 0.0, 1e-3);
  EXPECT_NEAR(up_w.z(), 9.81, 1e-3);
  for (double w : f.imu.gyro) EXPECT_NEAR(w, 0.0, 1e-6);
  // With the camera's noise and bias: still within a few sigma.
  const Simulator noisy(s, load_camera(kConfigs + "/cameras/camboard_nano.yaml"), 3);
  const auto n = noisy.frame(2).imu.accel;
  EXPECT_NEAR(std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), 9.81, 0.3);
}

TEST(Simulator, AccelerometerSeesTheTrajectorysAcceleration) {
  // A smoothstep approach accelerates at the start: specific force exceeds g there.
  Scene s = plane_scene(0.9);
  s.trajectory.to = {0, 0, 0.3};
  s.frames = 30;  // 0.5 s at 60 Hz: a brisk move
  const Simulator sim(s, quiet_camera(), 1);
  // Moving down from rest: the acceleration points down, so |specific force| < g.
  const auto a = sim.frame(1).imu.accel;
  EXPECT_LT(std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]), 9.81 - 1.0);
}

TEST(Simulator, DeterministicForASeed) {
  const Scene s = load_scene(kConfigs + "/scenes/table_objects.yaml");
  const CameraModel cam = load_camera(s.camera);
  const Simulator a(s, cam, 5), b(s, cam, 5), c(s, cam, 6);
  const SimFrame fa = a.frame(17), fb = b.frame(17), fc = c.frame(17);
  EXPECT_EQ(fa.depth.depth, fb.depth.depth);
  EXPECT_EQ(fa.imu.accel, fb.imu.accel);
  EXPECT_NE(fa.depth.depth, fc.depth.depth);
}

// ---------------------------------------------------------------- ground truth

TEST(GroundTruth, GraspPointsAlongTheMinorAxisParallelToTheSupport) {
  SceneObject box{"box", {0, 0, 0.04}, Eigen::Matrix3d::Identity(), {0.03, 0.06, 0.04},
                  Vector3d::UnitZ(), -1};
  auto g = grasp_points(box, Vector3d(0, 1, -1).normalized());
  EXPECT_TRUE(g[0].isApprox(Vector3d(-0.03, 0, 0.04)));
  EXPECT_TRUE(g[1].isApprox(Vector3d(0.03, 0, 0.04)));
  // Standing on its long side the vertical extent is the smallest, but it is
  // not parallel to the table: the minor horizontal axis (y, 0.05) wins.
  SceneObject tall{"tall", {0, 0, 0.1}, Eigen::Matrix3d::Identity(), {0.08, 0.05, 0.01},
                   Vector3d::UnitZ(), -1};
  g = grasp_points(tall, Vector3d::UnitY());
  EXPECT_NEAR((g[1] - g[0]).norm(), 0.10, 1e-12);
  EXPECT_NEAR(std::abs((g[1] - g[0]).normalized().y()), 1.0, 1e-12);
  // An upright cylinder: across the camera's view, at the radius.
  SceneObject mug{"mug", {0, 0, 0.05}, Eigen::Matrix3d::Identity(), {0.04, 0.04, 0.05},
                  Vector3d::UnitZ(), 2};
  g = grasp_points(mug, Vector3d(0, 1, -0.5).normalized());
  EXPECT_NEAR((g[1] - g[0]).norm(), 0.08, 1e-12);
  EXPECT_NEAR(std::abs((g[1] - g[0]).normalized().x()), 1.0, 1e-12);
}

TEST(GroundTruth, LeverIsGraspedTopAndBottom) {
  const Scene s = load_scene(kConfigs + "/scenes/door_lever.yaml");
  ASSERT_EQ(s.objects.size(), 2u);  // the rosette (a thing) and the bar
  ASSERT_EQ(s.objects[1].name, "lever");
  const auto g = grasp_points(s.objects[1], Vector3d::UnitY());
  const Vector3d d = g[1] - g[0];
  EXPECT_NEAR(d.norm(), 0.022, 1e-9);  // the lever's vertical width
  EXPECT_NEAR(std::abs(d.normalized().z()), 1.0, 1e-9);
}

TEST(GroundTruth, VisibleObjectsInCameraFrame) {
  const Scene s = load_scene(kConfigs + "/scenes/table_objects.yaml");
  const Simulator sim(s, load_camera(s.camera), 1);
  const SimFrame f = sim.frame(60);
  EXPECT_EQ(f.truth.mode, "tabletop");
  ASSERT_EQ(f.truth.objects.size(), 3u);
  for (const auto& o : f.truth.objects) {
    EXPECT_GT(o.visible_pixels, 10);
    EXPECT_GT(o.centroid[2], 0.1);  // in front of the camera
    EXPECT_LT(o.centroid[2], 1.0);
  }
}

// What the scene does not mark graspable (clutter, the book under the
// eraser, a keypad's keys) is listed as an ungraded thing: its true box in
// the camera frame, which the recording keeps.
TEST(GroundTruth, UngradedThingsAreBoxesInTheCameraFrame) {
  const Scene s = load_scene(kConfigs + "/scenes/book_on_table.yaml");
  const Simulator sim(s, load_camera(s.camera), 1);
  const SimFrame f = sim.frame(10);
  ASSERT_EQ(f.truth.objects.size(), 1u);
  EXPECT_EQ(f.truth.objects[0].name, "eraser");
  ASSERT_EQ(f.truth.others.size(), 1u);
  const GroundTruthOther& book = f.truth.others[0];
  EXPECT_EQ(book.name, "book");
  // The book's centre is (0, 0, 0.0125) in the world, 0.0125 below the eraser's.
  const Eigen::Matrix3d rt = f.pose.rotation.transpose();
  const Vector3d want = rt * (Vector3d(0, 0, 0.0125) - f.pose.position);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(book.center[a], want[a], 1e-9);
  EXPECT_NEAR(book.half[0], 0.12, 1e-12);
  EXPECT_NEAR(book.half[1], 0.085, 1e-12);
  EXPECT_NEAR(book.half[2], 0.0125, 1e-12);
  // Its third axis is the world's up, seen from the camera.
  const Vector3d up = rt * Vector3d::UnitZ();
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(book.axes[2][a], up[a], 1e-9);
  const GroundTruth back = parse_truth_line(format_truth_line(10, 1.0, f.truth), "line 11");
  ASSERT_EQ(back.others.size(), 1u);
  EXPECT_EQ(back.others[0].name, "book");
  for (int a = 0; a < 3; ++a) {
    EXPECT_DOUBLE_EQ(back.others[0].center[a], book.center[a]);
    EXPECT_DOUBLE_EQ(back.others[0].half[a], book.half[a]);
    for (int b = 0; b < 3; ++b) EXPECT_DOUBLE_EQ(back.others[0].axes[a][b], book.axes[a][b]);
  }
  // A keypad's keys are things too; the scene has no graded object.
  const Scene k = load_scene(kConfigs + "/scenes/keypad.yaml");
  EXPECT_EQ(std::count_if(k.objects.begin(), k.objects.end(), [](const SceneObject& o) { return o.graded; }), 0);
  EXPECT_EQ(k.objects.size(), 12u);
  // A lever's rosette is a thing, its bar the graded handle; a cabinet's pull
  // is graded, its box 7 mm proud of the door (2 mm feet, a 5 mm bar).
  const Scene lv = load_scene(kConfigs + "/scenes/door_lever.yaml");
  ASSERT_EQ(lv.objects.size(), 2u);
  EXPECT_TRUE(lv.objects[0].name == "lever_rosette" && !lv.objects[0].graded);
  EXPECT_TRUE(lv.objects[1].name == "lever" && lv.objects[1].graded);
  const Scene pull = load_scene(kConfigs + "/scenes/cabinet_pull.yaml");
  ASSERT_EQ(pull.objects.size(), 1u);
  EXPECT_TRUE(pull.objects[0].graded);
  EXPECT_NEAR(pull.objects[0].centroid.y(), -(0.002 + 0.0025), 1e-12);  // the door's face is y = 0, its normal -y
  EXPECT_NEAR(pull.objects[0].half_extents.x(), 0.08, 1e-12);
  EXPECT_NEAR(pull.objects[0].half_extents.z(), 0.0025, 1e-12);
  // A scene's target must be a graded object; the truth names it.
  const Scene pt = load_scene(kConfigs + "/scenes/pass_and_take.yaml");
  EXPECT_EQ(pt.target, "taken");
  const SimFrame pf = Simulator(pt, load_camera(pt.camera), 1).frame(80);
  EXPECT_EQ(pf.truth.target, "taken");
  EXPECT_EQ(parse_truth_line(format_truth_line(80, 1.0, pf.truth), "x").target, "taken");
  const auto bad = fresh_dir("bad_target") / "s.yaml";
  std::ofstream(bad) << "mode: tabletop\ntarget: book\nobjects:\n  - {type: table, size: [1, 1]}\n"
                        "  - {type: box, name: book, size: [0.2, 0.1, 0.03], position: [0, 0, 0.015]}\n";
  EXPECT_THAT([&] { load_scene(bad.string()); },
              ThrowsMessage<ConfigError>(HasSubstr("s.yaml:2:9: no graded object named 'book' for 'target'")));
  // A malformed entry names the line.
  EXPECT_THAT([] { parse_truth_line(R"({"mode": "tabletop", "others": [{"center": [0, 0, 1]}]})", "gt.jsonl:3"); },
              ThrowsMessage<ConfigError>(HasSubstr("gt.jsonl:3: an entry of 'others' needs")));
  EXPECT_THAT(
      [] {
        parse_truth_line(
            R"({"mode": "tabletop", "others": [{"center": [0, 0, 1], "axes": [[1,0,0],[0,1,0],[0,0,1]], "half": [0.1, -1, 0]}]})",
            "gt.jsonl:4");
      },
      ThrowsMessage<ConfigError>(HasSubstr("gt.jsonl:4: 'half' of an entry of 'others' must be >= 0")));
}

// A bending reach: the path runs from `from` through each via point to `to`,
// smoothly (its direction at a via point is its neighbours' chord), so a scene
// can have the hand head for one object and veer to another.
TEST(Trajectory, ThroughViaPointsSmoothly) {
  Scene s = load_scene(kConfigs + "/scenes/veer_and_take.yaml");
  ASSERT_EQ(s.trajectory.via.size(), 1u);
  s.trajectory.tremor_mm = 0;
  const Simulator sim(s, load_camera(s.camera), 1);
  const double t_end = sim.duration();
  auto at = [&](double t) { return sim.pose_at(t).position; };
  EXPECT_LT((at(0) - s.trajectory.from).norm(), 1e-9);
  EXPECT_LT((at(t_end) - s.trajectory.to).norm(), 1e-9);
  // Equal parameter per segment and a symmetric speed profile: half-way in time is the via point.
  EXPECT_LT((at(t_end / 2) - s.trajectory.via[0]).norm(), 1e-9);
  const Eigen::Vector3d v = (at(t_end / 2 + 1e-4) - at(t_end / 2 - 1e-4)).normalized();
  EXPECT_GT(v.dot((s.trajectory.to - s.trajectory.from).normalized()), 0.9999);
  // No corner: the path turns by about 50 deg in all (a straight line through
  // the via point would turn all of that between two frames), spread over
  // many frames, at most 5 deg from one frame to the next.
  const double dt = 1.0 / sim.camera().rate_hz;
  const double total = std::acos((s.trajectory.via[0] - s.trajectory.from).normalized().dot(
                           (s.trajectory.to - s.trajectory.via[0]).normalized())) * 180 / std::numbers::pi;
  EXPECT_GT(total, 40.0);
  double sharpest = 0;
  for (double t = dt; t + 2 * dt < t_end; t += dt) {
    const Eigen::Vector3d a = at(t + dt) - at(t), b = at(t + 2 * dt) - at(t + dt);
    sharpest = std::max(sharpest, std::acos(std::min(1.0, a.normalized().dot(b.normalized()))));
  }
  EXPECT_LT(sharpest * 180 / std::numbers::pi, 5.0);
  // The via list is x y z of each point in turn.
  const auto bad = fresh_dir("bad_via") / "s.yaml";
  std::ofstream(bad) << "mode: tabletop\ntrajectory: {via: [0, 0.1]}\nobjects:\n  - {type: table, size: [1, 1]}\n";
  EXPECT_THAT([&] { load_scene(bad.string()); },
              ThrowsMessage<ConfigError>(HasSubstr("s.yaml:2:19: 2 numbers: x y z of each point in turn")));
}

// ---------------------------------------------------------------- record / read

TEST(Record, RoundTripThroughTheTumReaderIsEqualWithinQuantisation) {
  const auto dir = fresh_dir("roundtrip");
  RecordOptions o;
  o.scene = kConfigs + "/scenes/table_objects.yaml";
  o.out_dir = dir.string();
  o.frames = 6;
  o.seed = 9;
  ASSERT_EQ(record_sequence(o), 6);
  const Scene scene = load_scene(o.scene);
  Scene six = scene;
  six.frames = 6;
  const Simulator sim(six, load_camera(scene.camera), 9);

  testing::NodeHarness dut("tum_source", "{path: '" + dir.string() + "'}");
  for (int i = 0; i < 6; ++i) {
    ASSERT_TRUE(dut.run());
    const SimFrame expect = sim.frame(i);
    const auto* depth = dut.output<DepthFrame>("depth");
    ASSERT_NE(depth, nullptr);
    ASSERT_EQ(depth->depth.size(), expect.depth.depth.size());
    EXPECT_EQ(depth->camera.width, 160);
    EXPECT_NEAR(depth->camera.fx, expect.depth.camera.fx, 1e-9);
    for (std::size_t k = 0; k < depth->depth.size(); ++k)
      ASSERT_NEAR(depth->depth[k], expect.depth.depth[k], 0.5 / 5000 + 1e-6) << k;
    const auto* imu = dut.output<ImuSample>("imu");
    ASSERT_NE(imu, nullptr);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(imu->accel[a], expect.imu.accel[a], 1e-6);
    EXPECT_EQ(imu->imu_to_camera, expect.imu.imu_to_camera);
    const auto* truth = dut.output<GroundTruth>("truth");
    ASSERT_NE(truth, nullptr);
    ASSERT_EQ(truth->objects.size(), expect.truth.objects.size());
    for (std::size_t k = 0; k < truth->objects.size(); ++k)
      for (int a = 0; a < 3; ++a)
        EXPECT_NEAR(truth->objects[k].grasp[0][a], expect.truth.objects[k].grasp[0][a], 1e-12);
  }
  EXPECT_FALSE(dut.run());  // end of stream
}

// Every shipped scene renders with every shipped camera: one test per camera
// (each renders the 20 scenes; under ASan the VGA camera alone takes ~30 s).
// Of the pixels whose surface lies within the camera's range (not out of
// range, not without a return or in the projector's shadow), most have
// depth; a camera's near limit may leave a close scene blank (Kinect v1
// from 40 cm), but most scenes are seen.
class EveryShippedScene : public ::testing::TestWithParam<std::string> {};

TEST_P(EveryShippedScene, RendersWithThisCamera) {
  const CameraModel camera = load_camera(kConfigs + "/cameras/" + GetParam() + ".yaml");
  int scenes = 0, seen = 0;
  for (const auto& e : fs::recursive_directory_iterator(kConfigs + "/scenes")) {
    if (e.path().extension() != ".yaml") continue;
    ++scenes;
    const Scene s = load_scene(e.path().string());
    const Simulator sim(s, camera, 1);
    // The closest frame; for a camera with a near limit the farthest (the
    // approach starts far).
    const bool near_limit = camera.intrinsics.min_range > 0.1;
    const SimFrame f = sim.frame(near_limit ? 0 : sim.frames() - 1);
    std::size_t returns = 0;
    for (std::uint8_t flag : f.depth.flags) returns += (flag & (kPixelOutOfRange | kPixelNoReturn)) == 0;
    EXPECT_GE(valid_pixels(f.depth), returns / 2) << e.path() << " " << GetParam();
    if (!near_limit) {  // every scene is seen
      EXPECT_GT(valid_pixels(f.depth), f.depth.depth.size() / 5) << e.path() << " " << GetParam();
    }
    seen += returns > f.depth.depth.size() / 5;
    EXPECT_EQ(f.truth.mode, s.mode);
    if (s.support >= 0) {  // the hidden share of the support is measured
      EXPECT_GE(f.truth.support_hidden, 0.0) << e.path();
      EXPECT_LE(f.truth.support_hidden, 1.0) << e.path();
    }
  }
  EXPECT_GE(scenes, 20);  // 10 scenes + 10 in sweeps/
  EXPECT_GE(seen, scenes / 2) << GetParam();
}

INSTANTIATE_TEST_SUITE_P(Record, EveryShippedScene,
                         ::testing::Values("camboard_nano", "pmd_224x172", "qvga_320x240", "vga_640x480",
                                           "kinect_v1", "realsense_d435", "azure_kinect_wfov", "phone_lidar"));

TEST(Record, EveryShippedCameraIsTested) {
  int cameras = 0;
  for (const auto& c : fs::directory_iterator(kConfigs + "/cameras"))
    cameras += c.path().extension() == ".yaml";
  EXPECT_EQ(cameras, 8) << "a new camera file: add it to EveryShippedScene's values";
}

TEST(Record, AFolderIsNotAScene) {
  try {
    load_scene(kConfigs + "/scenes/sweeps");
    ADD_FAILURE() << "a folder loaded as a scene";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("sweeps: is a folder, not a scene file"), std::string::npos) << e.what();
  }
}

TEST(Record, ThenAppendsScenesWithContinuingFramesStampsAndModes) {
  const auto dir = fresh_dir("then");
  RecordOptions o;
  o.scene = kConfigs + "/scenes/table_objects.yaml";
  o.then = {kConfigs + "/scenes/door_knob.yaml"};
  o.out_dir = dir.string();
  o.frames = 5;
  EXPECT_EQ(record_sequence(o), 10);
  const TumSequence seq = open_tum(dir.string(), CameraIntrinsics{}, 1.0);
  ASSERT_EQ(seq.depth.size(), 10u);
  ASSERT_EQ(seq.truth.size(), 10u);
  for (std::size_t i = 1; i < seq.depth.size(); ++i)
    EXPECT_NEAR(seq.depth[i].stamp - seq.depth[i - 1].stamp, 1.0 / 60.0, 1e-5) << i;  // no gap, no repeat
  for (std::size_t i = 0; i < 10; ++i) EXPECT_EQ(seq.truth[i].mode, i < 5 ? "tabletop" : "doorknob") << i;
  o.then = {kConfigs + "/scenes/nowhere.yaml"};
  EXPECT_THROW(record_sequence(o), ConfigError);
}

// An --out the file system cannot look at (a name longer than NAME_MAX) is
// the --out error, not an uncaught filesystem_error.
TEST(Record, AnOutPathTooLongIsAConfigError) {
  RecordOptions o;
  o.scene = kConfigs + "/scenes/table_objects.yaml";
  o.out_dir = (fresh_dir("long") / std::string(400, 'R')).string();
  o.frames = 2;
  try {
    record_sequence(o);
    ADD_FAILURE() << "recorded into a 400-character name";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("--out"));
    EXPECT_THAT(e.what(), HasSubstr("File name too long"));
  }
}

// ---------------------------------------------------------------- bad input

// A small valid sequence to break in different ways.
fs::path small_sequence(const std::string& name) {
  const auto dir = fresh_dir(name);
  RecordOptions o;
  o.scene = kConfigs + "/scenes/table_objects.yaml";
  o.out_dir = dir.string();
  o.frames = 4;
  record_sequence(o);
  return dir;
}

std::string open_error(const fs::path& dir) {
  try {
    open_tum(dir.string(), CameraIntrinsics{}, 5000);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

void rewrite(const fs::path& file, const std::string& text) { std::ofstream(file) << text; }

TEST(TumReader, MissingFolderAndFiles) {
  EXPECT_THAT(open_error("/no/such/sequence"), HasSubstr("not a folder"));
  const auto dir = fresh_dir("empty");
  EXPECT_THAT(open_error(dir), HasSubstr("depth.txt: cannot open"));
}

TEST(TumReader, TimestampsOutOfOrderOrDuplicated) {
  const auto dir = small_sequence("order");
  rewrite(dir / "depth.txt", "# c\n0.1 depth/000000.png\n0.05 depth/000001.png\n");
  EXPECT_THAT(open_error(dir), HasSubstr("depth.txt:3: timestamp 0.05 is out of order"));
  rewrite(dir / "depth.txt", "0.1 depth/000000.png\n0.1 depth/000001.png\n");
  EXPECT_THAT(open_error(dir), HasSubstr("depth.txt:2: timestamp 0.1 is duplicated"));
  rewrite(dir / "depth.txt", "0.1 depth/000000.png extra\n");
  EXPECT_THAT(open_error(dir), HasSubstr("depth.txt:1: expected 'timestamp depth/NAME.png'"));
}

TEST(TumReader, NanOrGarbageInTheAccelerometer) {
  const auto dir = small_sequence("nan");
  rewrite(dir / "accelerometer.txt", "0.0 0 0 9.81\n0.1 nan 0 9.81\n");
  EXPECT_THAT(open_error(dir), HasSubstr("accelerometer.txt:2: value 'nan' is not finite"));
  rewrite(dir / "accelerometer.txt", "0.0 0 zero 9.81\n");
  EXPECT_THAT(open_error(dir), HasSubstr("accelerometer.txt:1: 'zero' is not a number"));
  rewrite(dir / "accelerometer.txt", "0.0 0 0 inf\n");
  EXPECT_THAT(open_error(dir), HasSubstr("is not finite"));
}

TEST(TumReader, AccelerometerGapsAndAbsence) {
  const auto dir = small_sequence("gaps");
  // Only the first frame has a sample within the gap limit.
  rewrite(dir / "accelerometer.txt", "0.0 0 0 9.81\n");
  {
    testing::NodeHarness dut("tum_source", "{path: '" + dir.string() + "', max_accel_gap: 0.01}");
    ASSERT_TRUE(dut.run());
    EXPECT_NE(dut.output<ImuSample>("imu"), nullptr);
    dut.clear();
    ASSERT_TRUE(dut.run());
    EXPECT_EQ(dut.output<ImuSample>("imu"), nullptr);  // 16.7 ms away: no gravity for it
  }
  fs::remove(dir / "accelerometer.txt");
  testing::NodeHarness dut("tum_source", "{path: '" + dir.string() + "'}");
  ASSERT_TRUE(dut.run());
  EXPECT_EQ(dut.output<ImuSample>("imu"), nullptr);
  EXPECT_NE(dut.output<DepthFrame>("depth"), nullptr);
}

// gyroscope.txt (graspflow record writes it) gives the frame's IMU sample its
// angular velocity, nearest in time within the same gap; bad lines are errors
// naming the file and line, as the accelerometer's.
TEST(TumReader, TheGyroscopeJoinsTheAccelerometersSample) {
  const auto dir = small_sequence("gyro");
  rewrite(dir / "accelerometer.txt", "0.0 0 0 9.81\n0.0166667 0 0 9.81\n");
  rewrite(dir / "gyroscope.txt", "# timestamp wx wy wz\n0.0 0.1 -0.2 0.3\n");
  {
    testing::NodeHarness dut("tum_source", "{path: '" + dir.string() + "', max_accel_gap: 0.01}");
    ASSERT_TRUE(dut.run());
    const ImuSample* s = dut.output<ImuSample>("imu");
    ASSERT_NE(s, nullptr);
    EXPECT_TRUE(s->has_gyro);
    EXPECT_DOUBLE_EQ(s->gyro[0], 0.1);
    EXPECT_DOUBLE_EQ(s->gyro[1], -0.2);
    EXPECT_DOUBLE_EQ(s->gyro[2], 0.3);
    dut.clear();
    ASSERT_TRUE(dut.run());
    s = dut.output<ImuSample>("imu");
    ASSERT_NE(s, nullptr);  // its accelerometer sample, but no gyroscope one within 10 ms
    EXPECT_FALSE(s->has_gyro);
  }
  rewrite(dir / "gyroscope.txt", "0.0 0.1 nan 0.3\n");
  EXPECT_THAT(open_error(dir), HasSubstr("gyroscope.txt:1: value 'nan' is not finite"));
  rewrite(dir / "gyroscope.txt", "0.0 0.1 0.3\n");
  EXPECT_THAT(open_error(dir), HasSubstr("gyroscope.txt:1: expected 'timestamp wx wy wz'"));
  rewrite(dir / "gyroscope.txt", "0.1 0 0 0\n0.0 0 0 0\n");
  EXPECT_THAT(open_error(dir), HasSubstr("gyroscope.txt:2: timestamp out of order"));
}

TEST(TumReader, BadPngsFailTheirFrameOnlyAndNameTheFile) {
  const auto dir = small_sequence("png");
  // Frame 1: missing. Frame 2: truncated. Frame 3: 8-bit.
  fs::remove(dir / "depth/000001.png");
  {
    const auto p = dir / "depth/000002.png";
    const auto size = fs::file_size(p);
    fs::resize_file(p, size / 2);
  }
  {
    // A valid 8-bit greyscale PNG of 1x1 pixel.
    const unsigned char png8[] = {
        0x89, 0x50, 0x4E, 0x47, 0x0D, 0x0A, 0x1A, 0x0A, 0x00, 0x00, 0x00, 0x0D, 0x49, 0x48, 0x44,
        0x52, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x01, 0x08, 0x00, 0x00, 0x00, 0x00, 0x3A,
        0x7E, 0x9B, 0x55, 0x00, 0x00, 0x00, 0x0A, 0x49, 0x44, 0x41, 0x54, 0x78, 0x9C, 0x63, 0x60,
        0x00, 0x00, 0x00, 0x02, 0x00, 0x01, 0xE5, 0x27, 0xDE, 0xFC, 0x00, 0x00, 0x00, 0x00, 0x49,
        0x45, 0x4E, 0x44, 0xAE, 0x42, 0x60, 0x82};
    std::ofstream(dir / "depth/000003.png", std::ios::binary)
        .write(reinterpret_cast<const char*>(png8), sizeof png8);
  }
  const auto r = run_graph("nodes:\n  - {id: source, type: tum_source, params: {path: '" +
                           dir.string() + "'}}\n");
  ASSERT_EQ(r.records.size(), 4u);
  EXPECT_EQ(r.records[0].outcome, Outcome::kProcessed);
  for (int i = 1; i < 4; ++i) {
    EXPECT_EQ(r.records[i].outcome, Outcome::kFailed) << i;
    EXPECT_EQ(r.records[i].failed_node, "source");
    EXPECT_THAT(r.records[i].error, HasSubstr("00000" + std::to_string(i) + ".png"));
  }
  EXPECT_THAT(r.records[1].error, HasSubstr("missing (listed at depth.txt:4)"));
  EXPECT_THAT(r.records[3].error, HasSubstr("expected a 16-bit greyscale PNG, found 8-bit"));
}

TEST(TumReader, ImageSizeDifferentFromCameraYaml) {
  const auto dir = small_sequence("size");
  std::ifstream in(dir / "camera.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  text.replace(text.find("width: 160"), 10, "width: 170");
  rewrite(dir / "camera.yaml", text);
  const TumSequence seq = open_tum(dir.string(), {}, 5000);
  try {
    read_tum_depth(seq, 0);
    FAIL() << "size mismatch not detected";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("000000.png: image is 160x120 but the camera is 170x120 (camera.yaml)"));
  }
}

TEST(TumReader, BadCameraYamlAndGroundTruth) {
  const auto dir = small_sequence("camyaml");
  rewrite(dir / "camera.yaml", "width: 160\nheigth: 120\n");
  EXPECT_THAT(open_error(dir), HasSubstr("unknown key 'heigth'"));
  rewrite(dir / "camera.yaml", "width: [1\n");
  EXPECT_THAT(open_error(dir), HasSubstr("YAML syntax error"));
  // Only a width: the rest is not made up from a default camera.
  rewrite(dir / "camera.yaml", "width: 160\n");
  EXPECT_THAT(open_error(dir), HasSubstr("camera.yaml has no 'height'"));
  EXPECT_THAT(open_error(dir), HasSubstr("camera.yaml has no 'fx'"));
  EXPECT_THAT(open_error(dir), HasSubstr("camera.yaml has no 'fy'"));
  // imu_to_camera must be a rotation: zeros or a mirror would turn gravity around.
  for (const char* m : {"[0, 0, 0, 0, 0, 0, 0, 0, 0]", "[1, 0, 0, 0, 1, 0, 0, 0, -1]", "[1, 0, 0, 0, 1, 0]"}) {
    rewrite(dir / "camera.yaml", std::string("width: 160\nheight: 120\nfx: 80\nfy: 80\nimu_to_camera: ") + m + "\n");
    EXPECT_THAT(open_error(dir), HasSubstr("camera.yaml:5:")) << m;
    EXPECT_THAT(open_error(dir), HasSubstr("imu_to_camera")) << m;
  }
  rewrite(dir / "camera.yaml", "width: 160\nheight: 120\nfx: 80\nfy: 80\nimu_to_camera: [0, -1, 0, 0, 0, -1, 1, 0, 0]\n");
  EXPECT_NO_THROW(open_tum(dir.string(), CameraIntrinsics{}, 5000));
  rewrite(dir / "camera.yaml", "width: 160\nheight: 120\nfx: 80\nfy: 80\n");
  const TumSequence centred = open_tum(dir.string(), CameraIntrinsics{}, 5000);
  EXPECT_DOUBLE_EQ(centred.camera.cx, 79.5);
  EXPECT_DOUBLE_EQ(centred.camera.cy, 59.5);
  fs::remove(dir / "camera.yaml");
  rewrite(dir / "groundtruth.jsonl", "{\"mode\": \"tabletop\"}\n");
  EXPECT_THAT(open_error(dir), HasSubstr("groundtruth.jsonl: 1 lines for 4 depth frames"));
  rewrite(dir / "groundtruth.jsonl", "{oops\n");
  EXPECT_THAT(open_error(dir), HasSubstr("groundtruth.jsonl:1: not valid JSON"));
}

// The depth noise model of a recording's camera.yaml: presets, explicit terms,
// a stereo camera's baseline and disparity noise; what is inconsistent or out
// of range is an error naming the file, the line and the valid range.
TEST(TumReader, CameraYamlDepthNoiseModel) {
  const auto dir = small_sequence("noise");
  const std::string base = "width: 160\nheight: 120\nfx: 80\nfy: 80\ncx: 79.5\ncy: 59.5\n";
  rewrite(dir / "camera.yaml", base + "depth_noise: {preset: kinect_v1}\n");
  DepthNoise n = open_tum(dir.string(), CameraIntrinsics{}, 5000).camera.noise;
  EXPECT_DOUBLE_EQ(n.sigma2, 0.001425);
  // With the depth image's rounding to its unit (1 / depth_scale: 0.2 mm).
  EXPECT_DOUBLE_EQ(n.quantum, 1.0 / 5000);
  const double model = 0.0005 + 4 * 0.001425;
  EXPECT_NEAR(n.at(2.0), std::sqrt(model * model + 0.0002 * 0.0002 / 12), 1e-12);
  rewrite(dir / "camera.yaml", base + "depth_scale: 1000\ndepth_noise: {preset: kinect_v1}\n");
  EXPECT_DOUBLE_EQ(open_tum(dir.string(), CameraIntrinsics{}, 5000).camera.noise.quantum, 0.001);
  // A preset with one term replaced; a stereo camera: sigma2 = 0.08 / (80 x 0.05).
  rewrite(dir / "camera.yaml", base + "depth_noise: {preset: kinect_v1, sigma0: 0.002}\n");
  n = open_tum(dir.string(), CameraIntrinsics{}, 5000).camera.noise;
  EXPECT_DOUBLE_EQ(n.sigma0, 0.002);
  EXPECT_DOUBLE_EQ(n.sigma2, 0.001425);
  rewrite(dir / "camera.yaml", base + "depth_noise: {sigma0: 0.001, baseline: 0.05, disparity_std_px: 0.08}\n");
  n = open_tum(dir.string(), CameraIntrinsics{}, 5000).camera.noise;
  EXPECT_NEAR(n.sigma2, 0.02, 1e-12);
  // Without the section: unknown (thresholds fall back to the paper's).
  rewrite(dir / "camera.yaml", base);
  EXPECT_FALSE(open_tum(dir.string(), CameraIntrinsics{}, 5000).camera.noise.known());
  // Bad input, each named by file, line and column.
  rewrite(dir / "camera.yaml", base + "depth_noise: {sigma1: -0.01}\n");
  EXPECT_THAT(open_error(dir), HasSubstr("camera.yaml:7:"));
  EXPECT_THAT(open_error(dir), HasSubstr("sigma1"));
  EXPECT_THAT(open_error(dir), HasSubstr(">= 0"));
  rewrite(dir / "camera.yaml", base + "depth_noise: {preset: kinect}\n");
  EXPECT_THAT(open_error(dir), HasSubstr("kinect_v1"));  // the valid choices are listed
  rewrite(dir / "camera.yaml", base + "depth_noise: {baseline: 0.05}\n");
  EXPECT_THAT(open_error(dir), HasSubstr("baseline and disparity_std_px go together"));
  rewrite(dir / "camera.yaml", base + "depth_noise: {sigma0: 0, sigma2: 0}\n");
  EXPECT_THAT(open_error(dir), HasSubstr("depth_noise gives no noise"));
  rewrite(dir / "camera.yaml", base + "depth_noise: {sigma0: .nan}\n");
  EXPECT_THAT(open_error(dir), HasSubstr("sigma0"));
  rewrite(dir / "camera.yaml", base + "min_range: 2\nmax_range: 1\n");
  EXPECT_THAT(open_error(dir), HasSubstr("max_range must exceed min_range"));
  // A smoothed camera (a phone's LiDAR, 5x5): neighbours' errors correlate by
  // 4/5, so their difference is sqrt(2/5) sigma, not sqrt(2) sigma.
  rewrite(dir / "camera.yaml", base + "depth_scale: 1000000\ndepth_noise: {preset: phone_lidar}\n");
  n = open_tum(dir.string(), CameraIntrinsics{}, 5000).camera.noise;
  EXPECT_DOUBLE_EQ(n.smoothing_px, 2.0);
  const double phone = 0.002 + 0.008 * 0.5;
  EXPECT_NEAR(n.difference(0.5), std::sqrt(0.4) * phone, 1e-8);
  rewrite(dir / "camera.yaml", base + "depth_scale: 1000000\ndepth_noise: {preset: phone_lidar, smoothing_px: 0}\n");
  EXPECT_NEAR(open_tum(dir.string(), CameraIntrinsics{}, 5000).camera.noise.difference(0.5), std::sqrt(2.0) * phone,
              1e-8);
  rewrite(dir / "camera.yaml", base + "depth_noise: {sigma0: 0.002, smoothing_px: 17}\n");
  EXPECT_THAT(open_error(dir), HasSubstr("smoothing_px"));
  EXPECT_THAT(open_error(dir), HasSubstr("camera.yaml:7:"));
}

// A camera file's simulated noise is what perception is told, unless the file
// gives a depth_noise section; a recording keeps it in its camera.yaml.
TEST(CameraModel, DepthNoiseFollowsTheSimulatedNoiseAndIsRecorded) {
  const CameraModel nano = load_camera(kConfigs + "/cameras/camboard_nano.yaml");
  EXPECT_NEAR(nano.intrinsics.noise.at(0.3), 0.005, 1e-9);
  EXPECT_NEAR(nano.intrinsics.noise.at(0.9), 0.008, 1e-9);
  const auto dir = small_sequence("noise_rec");  // the table scene: the CamBoard Nano
  const DepthNoise rec = open_tum(dir.string(), CameraIntrinsics{}, 5000).camera.noise;
  // The same model, with the rounding of the recording's 0.2 mm depth unit.
  EXPECT_DOUBLE_EQ(rec.quantum, 1.0 / 5000);
  EXPECT_NEAR(rec.at(0.3), std::sqrt(0.005 * 0.005 + 0.0002 * 0.0002 / 12), 1e-9);
  EXPECT_NEAR(rec.at(0.9), std::sqrt(0.008 * 0.008 + 0.0002 * 0.0002 / 12), 1e-9);
  // An explicit section wins over the simulated noise.
  const auto cams = fresh_dir("noise_cam");
  std::ofstream(cams / "c.yaml") << "width: 160\nheight: 120\nhfov_deg: 90\nvfov_deg: 68\n"
                                    "depth_noise: {preset: azure_kinect}\n";
  EXPECT_NEAR(load_camera((cams / "c.yaml").string()).intrinsics.noise.at(1.0), 0.002, 1e-12);
  std::ofstream(cams / "bad.yaml") << "width: 160\nheight: 120\ndepth_noise: {sigma2: -1}\n";
  try {
    load_camera((cams / "bad.yaml").string());
    ADD_FAILURE() << "a negative sigma2 was accepted";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("bad.yaml:3:"));
    EXPECT_THAT(e.what(), HasSubstr("sigma2"));
  }
}

TEST(Png16, RejectsNonPngAndTooShortFiles) {
  const auto dir = fresh_dir("png16");
  rewrite(dir / "a.png", "hello");
  EXPECT_THROW(read_png16((dir / "a.png").string()), std::runtime_error);
  EXPECT_THROW(read_png16((dir / "none.png").string()), std::runtime_error);
  Gray16Image img{3, 2, {0, 1, 2, 65535, 4000, 5}};
  write_png16((dir / "b.png").string(), img);
  EXPECT_EQ(read_png16((dir / "b.png").string()).pixels, img.pixels);
}

TEST(Png16, TruncatedFilesAndFoldersSayWhatIsWrong) {
  const auto dir = fresh_dir("png16_bad");
  Gray16Image img{64, 48, std::vector<std::uint16_t>(64 * 48)};
  for (std::size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = static_cast<std::uint16_t>(i * 37);
  write_png16((dir / "whole.png").string(), img);
  const auto size = fs::file_size(dir / "whole.png");
  fs::copy_file(dir / "whole.png", dir / "cut.png");
  fs::resize_file(dir / "cut.png", size / 2);
  auto message = [](const fs::path& p) {
    try {
      read_png16(p.string());
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("(read without error)");
  };
  EXPECT_THAT(message(dir / "cut.png"), HasSubstr("cut.png: truncated PNG"));
  fs::create_directories(dir / "folder.png");
  EXPECT_THAT(message(dir / "folder.png"), HasSubstr("folder.png: is a folder, not a PNG file"));
  EXPECT_THAT(message(dir / "none.png"), HasSubstr("none.png: cannot open: No such file"));
  // A header claiming a size its file cannot hold (deflate inflates at most
  // 1032:1) is refused before 512 MB are reserved for it (found by fuzz_png).
  const std::string big = GRASPFLOW_TEST_DATA_DIR "/fuzz/fuzz_png/claims_large_size.png";
  EXPECT_THAT(message(big), HasSubstr("25 bytes cannot hold 14848x14080 pixels"));
  // An image of zeros (a covered lens) compresses about as far as deflate can, and still reads.
  Gray16Image zeros{640, 480, std::vector<std::uint16_t>(640 * 480, 0)};
  write_png16((dir / "zeros.png").string(), zeros);
  EXPECT_EQ(read_png16((dir / "zeros.png").string()).pixels, zeros.pixels);
}

TEST(SceneFiles, AMissingFileListsThePlacesSearched) {
  try {
    load_scene("configs/scenes/no_such_scene.yaml");
    FAIL() << "a missing scene loaded";
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("configs/scenes/no_such_scene.yaml: cannot open scene file: no such file"));
    EXPECT_THAT(e.what(), HasSubstr("looked in: "));
    EXPECT_THAT(e.what(), HasSubstr(std::string(GRASPFLOW_SOURCE_DIR) + "/configs/scenes/no_such_scene.yaml"));
  }
}

TEST(SceneFiles, ErrorsNameTheFileAndLine) {
  const auto dir = fresh_dir("scenes");
  rewrite(dir / "s.yaml", "name: x\nobjects:\n  - {type: cube, size: [1, 1, 1]}\n");
  try {
    load_scene((dir / "s.yaml").string());
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("s.yaml:3:"));
    EXPECT_THAT(e.what(), HasSubstr("unknown object type 'cube'"));
  }
  rewrite(dir / "s.yaml", "objects:\n  - {type: sphere, radius: -1}\n");
  EXPECT_THROW(load_scene((dir / "s.yaml").string()), ConfigError);
  rewrite(dir / "c.yaml", "width: 160\nhfov: 90\n");
  try {
    load_camera((dir / "c.yaml").string());
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("c.yaml:2:1: unknown key 'hfov'"));
  }
  EXPECT_THROW(load_scene((dir / "missing.yaml").string()), ConfigError);
}

// Camera and scene files are read by the same visitor as node parameters:
// every problem at once, each with file:line:column, "did you mean", ranges.
TEST(ConfigFiles, EveryProblemAtOnceWithPlaceAndRange) {
  const auto dir = fresh_dir("config_all");
  rewrite(dir / "c.yaml",
          "width: 160\nheigth: 120\nfx: .nan\nmin_range: 0.5\nmax_range: 0.2\n"
          "noise: {std_at_30cm: -1, wave: 2}\n");
  try {
    load_camera((dir / "c.yaml").string());
    FAIL();
  } catch (const ConfigError& e) {
    const std::string w = e.what();
    EXPECT_THAT(w, HasSubstr("c.yaml:2:1: unknown key 'heigth' (did you mean 'height'?)"));
    EXPECT_THAT(w, HasSubstr("c.yaml:3:5: key 'fx' expects double, got '.nan'"));
    EXPECT_THAT(w, HasSubstr("key 'std_at_30cm': -1 is out of range [0, 0.5]"));
    EXPECT_THAT(w, HasSubstr("c.yaml:6:26: unknown key 'wave'"));
    EXPECT_EQ(e.diagnostics().size(), 4u) << w;  // the range check waits for readable values
  }
  rewrite(dir / "c.yaml", "width: 160\nmin_range: 0.5\nmax_range: 0.2\n");
  try {
    load_camera((dir / "c.yaml").string());
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_THAT(e.what(), HasSubstr("c.yaml:3:12: max_range (0.200000) must exceed min_range (0.500000)"));
  }
  rewrite(dir / "s.yaml",
          "frames: 0\nobjects:\n  - {type: box, size: [1, 1], colour: red}\n"
          "  - {type: sphere, radius: -1}\n  - {type: spere}\n");
  try {
    load_scene((dir / "s.yaml").string());
    FAIL();
  } catch (const ConfigError& e) {
    const std::string w = e.what();
    EXPECT_THAT(w, HasSubstr("s.yaml:1:9: key 'frames': 0 is out of range [1, 1000000]"));
    EXPECT_THAT(w, HasSubstr("s.yaml:3:31: unknown key 'colour'"));
    EXPECT_THAT(w, HasSubstr("s.yaml:3:23: box 'size' is [x, y, z], each > 0"));
    EXPECT_THAT(w, HasSubstr("s.yaml:4:28: key 'radius': -1 is out of range"));
    EXPECT_THAT(w, HasSubstr("unknown object type 'spere' (did you mean 'sphere'?)"));
  }
}

TEST(SimSource, MissingSceneIsAGraphError) {
  const auto d = diagnostics_of(
      "nodes:\n  - {id: source, type: sim_source, params: {scene: /no/scene.yaml}}\n");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_THAT(d[0].message, HasSubstr("/no/scene.yaml: cannot open scene file"));
}

TEST(SimSource, EmitsDepthImuAndTruth) {
  testing::NodeHarness dut("sim_source", "{scene: '" + kConfigs +
                                             "/scenes/door_knob.yaml', frames: 2, seed: 4}");
  ASSERT_TRUE(dut.run());
  EXPECT_EQ(dut.output<DepthFrame>("depth")->camera.width, 160);
  EXPECT_EQ(dut.output<GroundTruth>("truth")->mode, "doorknob");
  EXPECT_NE(dut.output<ImuSample>("imu"), nullptr);
  ASSERT_TRUE(dut.run());
  EXPECT_FALSE(dut.run());
}

// ---------------------------------------------------------------- PCD

TEST(PcdReader, RealFramesLoadWithTheRightSizeAndIntrinsics) {
  const std::vector<std::pair<std::string, std::size_t>> files = {
      {"milk_cartoon_all_small_clorox.pcd", 241407},
      {"frame_20121214T142255.814212.pcd", 271575},
      {"frame_20121214T142256.068683.pcd", 271395},
      {"frame_20121214T142256.332395.pcd", 271328}};
  for (const auto& [name, valid] : files) {
    const DepthFrame f = load_pcd_frame(kReal + "/" + name, {});
    EXPECT_EQ(f.camera.width, 640) << name;
    EXPECT_EQ(f.camera.height, 480) << name;
    EXPECT_EQ(valid_pixels(f), valid) << name;  // NaN points are invalid pixels
    EXPECT_NEAR(f.camera.fx, 525, 15) << name;   // a Kinect-class camera
    EXPECT_NEAR(f.camera.cx, 319.5, 5) << name;
  }
}

// Hostile PCD files fail with a reason before PCL sees them (Debian's PCL
// 1.13 reader segfaults on several of these), and in a folder a bad file fails
// its own frame only.
TEST(PcdReader, BadFilesFailWithAReasonAndOnlyTheirFrame) {
  const auto dir = fresh_dir("bad_pcd");
  auto write = [&](const std::string& name, const std::string& bytes) {
    std::ofstream(dir / name, std::ios::binary) << bytes;
    return (dir / name).string();
  };
  const std::string head = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";
  std::string random(4096, '\0');
  std::mt19937 rng(5);
  for (char& ch : random) ch = static_cast<char>(rng() & 0xff);
  const std::string zero_sizes = head + "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA binary_compressed\n" + std::string(8, '\0');
  const std::vector<std::pair<std::string, std::string>> cases = {
      {write("empty.pcd", ""), "empty file (0 bytes)"},
      {write("random.pcd", random), "not a PCD header line"},
      {write("zero_sizes.pcd", zero_sizes), "compressed data of size 0"},
      {write("no_points.pcd", head + "WIDTH 0\nHEIGHT 1\nPOINTS 0\nDATA ascii\n"), "the cloud has no points"},
      {write("huge.pcd", head + "WIDTH 400000000\nHEIGHT 1\nPOINTS 400000000\nDATA binary\n"),
       "more than the reader's limit of 1024 MiB"},
      {write("no_xyz.pcd", "VERSION 0.7\nFIELDS a b\nSIZE 4 4\nTYPE F F\nCOUNT 1 1\nWIDTH 1\nHEIGHT 1\nPOINTS 1\n"
                           "DATA ascii\n1 2\n"),
       "no 'x' field (FIELDS a b)"},
      {write("truncated.pcd", head + "WIDTH 100\nHEIGHT 1\nPOINTS 100\nDATA binary\n" + std::string(100, '\0')),
       "truncated: the header promises 1200 bytes of points, the file holds 100"},
      {write("no_data.pcd", head + "WIDTH 1\n"), "the header ends before its DATA line"},
      {write("points_mismatch.pcd", head + "WIDTH 4\nHEIGHT 2\nPOINTS 7\nDATA ascii\n"), "is not WIDTH x HEIGHT"},
      // PCL reads header lines past DATA (tests/data/fuzz/fuzz_pcd/data_starts_with_columns.pcd).
      {write("header_after_data.pcd", head + "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA binary\n# c\nCOLUMNS\xff" +
                                          std::string(40, '\0')),
       "the data after the DATA line begins like a header line ('COLUMNS...')"},
      // PCL has no type for a 1-byte float (tests/data/fuzz/fuzz_pcd/float_of_size_1.pcd).
      {write("float_size_1.pcd", "VERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 1\nTYPE F F F F\nCOUNT 1 1 1 1\n"
                                 "WIDTH 1\nHEIGHT 1\nPOINTS 1\nDATA ascii\n0 0 0 0\n"),
       "field 'rgb': TYPE F with SIZE 1 (a float is 4 or 8 bytes)"},
      // PCL stops reading the header at a bare CR line (tests/data/fuzz/fuzz_pcd/bare_cr_line.pcd).
      {write("bare_cr.pcd", "\r\n" + head + "WIDTH 2\nHEIGHT 1\nPOINTS 2\nDATA ascii\n0 0 1\n0 0 1\n"),
       "a header line is a bare carriage return"},
      // ... and in ascii data it returns the points before that line, with success.
      {write("bare_cr_data.pcd", head + "WIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA ascii\n0 0 1\n\r\n0 0 1\n0 0 1\n"),
       "ascii data line 2 (of 3 points) is empty (a bare carriage return)"},
      {write("short_ascii.pcd", head + "WIDTH 3\nHEIGHT 1\nPOINTS 3\nDATA ascii\n0 0 1\n"),
       "truncated: the ascii data holds 1 of the 3 points the header promises"},
  };
  for (const auto& [path, reason] : cases) {
    try {
      load_pcd_frame(path, {});
      ADD_FAILURE() << path << " loaded";
    } catch (const std::runtime_error& e) {
      EXPECT_THAT(e.what(), HasSubstr(path)) << path;
      EXPECT_THAT(e.what(), HasSubstr(reason)) << path;
    }
  }
  // A valid PCD passes the same check unchanged.
  const PcdHeader h = check_pcd_file(kReal + "/milk_cartoon_all_small_clorox.pcd");
  EXPECT_EQ(h.width, 640u);
  EXPECT_EQ(h.points, 307200u);
  EXPECT_EQ(h.data, "binary_compressed");
  // A folder of two good frames with the bad ones between them: every frame is
  // read, the bad ones fail alone.
  const auto folder = fresh_dir("mixed_pcd");
  fs::copy_file(kReal + "/frame_20121214T142255.814212.pcd", folder / "a.pcd");
  fs::copy_file(dir / "random.pcd", folder / "b.pcd");
  fs::copy_file(dir / "zero_sizes.pcd", folder / "c.pcd");
  fs::copy_file(kReal + "/frame_20121214T142256.068683.pcd", folder / "d.pcd");
  LoadOptions load;
  load.source_type = "pcd_source";
  load.source_params_yaml = "{path: '" + folder.string() + "'}";
  const auto r = run_graph(
      "nodes:\n  - {id: source, type: sim_source, params: {scene: '" + kConfigs +
          "/scenes/table_objects.yaml'}}\n",
      {}, {}, load);
  ASSERT_EQ(r.records.size(), 4u);
  EXPECT_EQ(r.count(Outcome::kProcessed), 2u);
  EXPECT_EQ(r.count(Outcome::kFailed), 2u);
}

TEST(PcdReader, FolderInputThroughTheCliReaderLookup) {
  ASSERT_EQ(reader_for(kReal), std::optional<std::string>("pcd_source"));
  ASSERT_EQ(reader_for(kReal + "/milk_cartoon_all_small_clorox.pcd"),
            std::optional<std::string>("pcd_source"));
  const auto dir = small_sequence("reader");
  EXPECT_EQ(reader_for(dir.string()), std::optional<std::string>("tum_source"));
  EXPECT_FALSE(reader_for("/no/such/path").has_value());
  LoadOptions load;
  load.source_type = "pcd_source";
  load.source_params_yaml = "{path: '" + kReal + "'}";
  load.overrides = {Override::parse("source.gravity=[-0.0019, 0.8213, 0.5705]")};
  RunOptions options;
  options.max_frames = 2;
  const auto r = run_graph(
      "nodes:\n  - {id: source, type: sim_source, params: {scene: '" + kConfigs +
          "/scenes/table_objects.yaml'}}\n",
      {}, options, load);
  ASSERT_EQ(r.records.size(), 2u);
  EXPECT_EQ(r.count(Outcome::kProcessed), 2u);
}

TEST(InspectGraph, RunsOnTheSimulatorARecordingAndTheRealFrames) {
  const std::string graph = GRASPFLOW_SOURCE_DIR "/graphs/inspect.yaml";
  const auto dir = small_sequence("inspect");
  const auto out = fresh_dir("inspect_out");
  for (const std::string& input : {std::string(), dir.string(), kReal}) {
    LoadOptions load;
    load.type_overrides.push_back(sinks::jsonl_output((out / "r.jsonl").string()));
    if (!input.empty()) {
      load.source_type = reader_for(input);
      load.source_params_yaml = "{path: '" + input + "'}";
    }
    RunOptions options;
    options.max_frames = 4;
    std::vector<double> medians;
    options.on_frame_values = [&](const FrameRecord& r, const FrameValues& v) {
      EXPECT_EQ(r.outcome, Outcome::kProcessed);
      medians.push_back(v.get<Scalar>("stats/median_depth")->value);
    };
    Graph(Graph::load(graph, load)).run(options);
    ASSERT_EQ(medians.size(), 4u) << input;
    for (double m : medians) EXPECT_GT(m, 0.2) << input;  // every source gives real depth
    for (double m : medians) EXPECT_LT(m, input == kReal ? 3.0 : 1.0) << input;
  }
}

TEST(PcdReader, CorruptOrMissingFiles) {
  const auto dir = fresh_dir("pcd");
  rewrite(dir / "bad.pcd", "# .PCD v0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n"
                           "WIDTH 10\nHEIGHT 1\nPOINTS 10\nDATA binary\nshort");
  EXPECT_THROW(load_pcd_frame((dir / "bad.pcd").string(), {}), std::runtime_error);
  EXPECT_THROW(load_pcd_frame((dir / "none.pcd").string(), {}), std::runtime_error);
  EXPECT_THROW(list_pcd_files(fresh_dir("nopcd").string()), std::runtime_error);
  // NaN points in an unorganized cloud are skipped, finite ones projected.
  rewrite(dir / "nan.pcd", "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                           "COUNT 1 1 1\nWIDTH 3\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 3\n"
                           "DATA ascii\n0 0 1\nnan nan nan\n0.1 0 1\n");
  const DepthFrame f = load_pcd_frame((dir / "nan.pcd").string(), {});
  EXPECT_EQ(valid_pixels(f), 2u);
  EXPECT_FLOAT_EQ(f.at(320, 240), 1.0f);  // (0,0,1) with fx=525, cx=319.5 rounds to u=320
}

TEST(PcdReader, IntrinsicsFit) {
  double f = 0, c = 0;
  EXPECT_TRUE(fit_axis({-0.1, 0.0, 0.1, 0.2}, {-2.5, 10, 22.5, 35}, f, c));
  EXPECT_NEAR(f, 125, 1e-9);
  EXPECT_NEAR(c, 10, 1e-9);
  EXPECT_FALSE(fit_axis({0.1}, {3}, f, c));
}

}  // namespace
}  // namespace graspflow::test
