#include "sim/simulator.h"

#include <Eigen/Geometry>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace graspflow::sources {

using Eigen::Matrix3d;
using Eigen::Vector3d;

namespace {

constexpr double kGravity = 9.81;
constexpr double kDeg = std::numbers::pi / 180.0;

std::uint64_t mix(std::uint64_t seed, std::uint64_t salt) {
  std::uint64_t z = seed * 0x9E3779B97F4A7C15ull + salt + 0x632BE59BD9B4E019ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

// Runs row(v) for every image row, rows side by side on TBB's workers (a
// render is a few ms to a few hundred; inside a running graph the source's
// rows share the graph's arena).
template <class Row>
void for_each_row(int height, const Row& row) {
  tbb::parallel_for(tbb::blocked_range<int>(0, height, 8), [&](const tbb::blocked_range<int>& rows) {
    for (int v = rows.begin(); v != rows.end(); ++v) row(v);
  });
}

double smoothstep(double x) {
  x = std::clamp(x, 0.0, 1.0);
  return x * x * (3 - 2 * x);
}

Vec3 to_array(const Vector3d& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

Matrix3d look_at(const Vector3d& eye, const Vector3d& target) {
  const Vector3d z = (target - eye).normalized();
  Vector3d up = Vector3d::UnitZ();
  if (std::abs(z.dot(up)) > 0.999) up = Vector3d::UnitY();
  const Vector3d x = z.cross(up).normalized();
  const Vector3d y = z.cross(x);
  Matrix3d r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = z;
  return r;
}

IdealRender render_ideal(const Scene& scene, const CameraIntrinsics& cam, const CameraPose& pose) {
  IdealRender out;
  out.width = cam.width;
  out.height = cam.height;
  const std::size_t n = static_cast<std::size_t>(cam.width) * cam.height;
  out.depth.assign(n, 0.0);
  out.primitive.assign(n, -1);
  out.cos_incidence.assign(n, 0.0f);
  // Every pixel is its own ray and writes only its own entries: rows in
  // parallel give the same image as one thread (no random source here).
  for_each_row(cam.height, [&](int v) {
    for (int u = 0; u < cam.width; ++u) {
      const Vector3d ray_c((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
      const Vector3d dir = (pose.rotation * ray_c).normalized();
      Hit hit;
      if (!cast_ray(scene, pose.position, dir, hit)) continue;
      const std::size_t i = static_cast<std::size_t>(v) * cam.width + u;
      // z depth = distance along the ray projected on the optical axis.
      out.depth[i] = hit.t * dir.dot(pose.rotation.col(2));
      out.primitive[i] = hit.primitive;
      out.cos_incidence[i] = static_cast<float>(std::abs(hit.normal.dot(dir)));
    }
  });
  return out;
}

void mark_shadows(const Scene& scene, const CameraIntrinsics& cam, const CameraPose& pose, double baseline,
                  IdealRender& ideal) {
  const std::size_t n = ideal.depth.size();
  ideal.shadowed.assign(n, 0);
  const Vector3d emitter = pose.position + baseline * pose.rotation.col(0);
  for_each_row(cam.height, [&](int v) {
    for (int u = 0; u < cam.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * cam.width + u;
      if (ideal.primitive[i] < 0) continue;
      const Vector3d ray_c((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0);
      const Vector3d p = pose.position + pose.rotation * (ray_c * ideal.depth[i]);
      const Vector3d to = p - emitter;
      const double dist = to.norm();
      Hit hit;
      // Something nearer than the point (by more than a millimetre) hides it.
      if (cast_ray(scene, emitter, to / dist, hit) && hit.t < dist - 1e-3) ideal.shadowed[i] = 1;
    }
  });
}

void add_geometric_artefacts(const NoiseModel& m, const CameraIntrinsics& cam, std::uint64_t seed, int frame,
                             IdealRender& ideal) {
  const bool silhouettes = m.edge_bleed_px > 0 || m.streak_rate > 0;
  if (!(m.multipath > 0) && !silhouettes) return;  // none of these artefacts: no copies, no passes
  const int w = ideal.width, h = ideal.height;
  const std::vector<double> z0 = ideal.depth;
  const std::vector<int> p0 = ideal.primitive;
  auto idx = [w](int u, int v) { return static_cast<std::size_t>(v) * w + u; };
  auto inside = [w, h](int u, int v) { return u >= 0 && v >= 0 && u < w && v < h; };
  std::mt19937_64 rng(mix(seed, 0xA27EFAC7000ull + static_cast<std::uint64_t>(frame)));
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  // Multipath (time of flight): light bounced off the other surface of a
  // concave corner arrives late, so pixels near where two surfaces meet (a
  // different primitive at about the same depth, not an occluding edge) read
  // farther, fading with the distance to the corner.
  if (m.multipath > 0) {
    const int r = m.multipath_px;
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const std::size_t i = idx(u, v);
        if (p0[i] < 0) continue;
        const double touch = std::max(0.01, 4.0 * z0[i] * r / cam.fx);  // about r pixels of surface
        int nearest = r + 1;
        for (int dv = -r; dv <= r && nearest > 1; ++dv) {
          for (int du = -r; du <= r; ++du) {
            const int d = std::max(std::abs(du), std::abs(dv));
            if (d >= nearest || !inside(u + du, v + dv)) continue;
            const std::size_t j = idx(u + du, v + dv);
            if (p0[j] >= 0 && p0[j] != p0[i] && std::abs(z0[j] - z0[i]) < touch) nearest = d;
          }
        }
        if (nearest <= r) ideal.depth[i] += m.multipath * (1.0 - static_cast<double>(nearest - 1) / r);
      }
    }
  }
  // Silhouettes: a pixel whose left or right neighbour is nearer by more
  // than flying_threshold lies on the background side of an object's edge.
  auto foreground_beside = [&](int u, int v, int dir) {
    const int uu = u + dir;
    if (!inside(uu, v)) return false;
    const std::size_t i = idx(u, v), j = idx(uu, v);
    return p0[j] >= 0 && (p0[i] < 0 || z0[i] - z0[j] > m.flying_threshold);
  };
  if (!silhouettes) return;
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      for (int dir : {-1, 1}) {
        if (!foreground_beside(u, v, dir)) continue;
        const double zf = z0[idx(u + dir, v)];
        const int fp = p0[idx(u + dir, v)];
        // Stereo matching fattens the foreground into the background.
        for (int k = 0; k < m.edge_bleed_px; ++k) {
          const int uu = u - dir * k;
          if (!inside(uu, v)) break;
          const std::size_t j = idx(uu, v);
          if (p0[j] >= 0 && z0[j] <= zf + m.flying_threshold) break;  // not background any more
          ideal.depth[j] = zf;
          ideal.primitive[j] = fp;
        }
        // A streak: mixed depths running away from the edge.
        if (m.streak_rate > 0 && uni(rng) < m.streak_rate) {
          const int len = 1 + static_cast<int>(uni(rng) * m.streak_length_px);
          for (int k = 0; k < len; ++k) {
            const int uu = u - dir * k;
            if (!inside(uu, v)) break;
            const std::size_t j = idx(uu, v);
            if (p0[j] < 0) break;
            const double t = (k + 1.0) / (len + 1.0);
            ideal.depth[j] = zf + t * (z0[j] - zf);
          }
        }
      }
    }
  }
}

std::array<Vector3d, 2> grasp_points(const SceneObject& o, const Vector3d& optical_axis) {
  const Vector3d n = o.support_normal.normalized();
  Vector3d axis;
  double half;
  const bool round_about_support =
      o.round_axis >= 0 && std::abs(o.axes.col(o.round_axis).normalized().dot(n)) > 0.9;
  if (round_about_support) {
    // Every in-plane direction is a minor axis: grasp across the camera's view.
    axis = n.cross(optical_axis);
    if (axis.norm() < 1e-6) axis = n.cross(Vector3d::UnitX());
    axis.normalize();
    half = o.half_extents[(o.round_axis + 1) % 3];
  } else {
    // The two object axes most parallel to the plane; the shorter of them.
    int best[2] = {-1, -1};
    double score[3];
    for (int a = 0; a < 3; ++a) score[a] = std::abs(o.axes.col(a).normalized().dot(n));
    int order[3] = {0, 1, 2};
    std::sort(order, order + 3, [&](int a, int b) { return score[a] < score[b]; });
    best[0] = order[0];
    best[1] = order[1];
    const int minor = o.half_extents[best[0]] <= o.half_extents[best[1]] ? best[0] : best[1];
    axis = o.axes.col(minor).normalized();
    half = o.half_extents[minor];
  }
  return {o.centroid - axis * half, o.centroid + axis * half};
}

Simulator::Simulator(Scene scene, CameraModel camera, std::uint64_t seed)
    : scene_(std::move(scene)), camera_(std::move(camera)), seed_(seed) {
  std::mt19937_64 rng(mix(seed, 0xB1A5));
  std::uniform_real_distribution<double> phase(0, 2 * std::numbers::pi);
  tremor_phase_ = {phase(rng), phase(rng), phase(rng)};
  std::normal_distribution<double> ab(0, camera_.imu.accel_bias_std), gb(0, camera_.imu.gyro_bias_std);
  accel_bias_ = {ab(rng), ab(rng), ab(rng)};
  gyro_bias_ = {gb(rng), gb(rng), gb(rng)};
}

namespace {

// The hand's path at s in [0, 1]: a straight line, or a Catmull-Rom curve
// through from, the via points and to (equal parameter per segment; the
// tangent at each inner point is parallel to the chord of its neighbours,
// so speed and direction change smoothly).
Vector3d path_point(const Trajectory& tr, double s) {
  if (tr.via.empty()) return tr.from + (tr.to - tr.from) * s;
  std::vector<Vector3d> k{tr.from};
  k.insert(k.end(), tr.via.begin(), tr.via.end());
  k.push_back(tr.to);
  const std::size_t segments = k.size() - 1;
  const double u = std::clamp(s, 0.0, 1.0) * static_cast<double>(segments);
  const std::size_t i = std::min(static_cast<std::size_t>(u), segments - 1);
  const double x = u - static_cast<double>(i);
  const Vector3d& p1 = k[i];
  const Vector3d& p2 = k[i + 1];
  const Vector3d& p0 = i == 0 ? p1 : k[i - 1];
  const Vector3d& p3 = i + 2 < k.size() ? k[i + 2] : p2;
  const Vector3d m1 = (p2 - p0) / (i == 0 ? 1.0 : 2.0);
  const Vector3d m2 = (p3 - p1) / (i + 2 < k.size() ? 2.0 : 1.0);
  const double x2 = x * x, x3 = x2 * x;
  return (2 * x3 - 3 * x2 + 1) * p1 + (x3 - 2 * x2 + x) * m1 + (-2 * x3 + 3 * x2) * p2 + (x3 - x2) * m2;
}

}  // namespace

Vector3d Simulator::position_at(double t) const {
  const Trajectory& tr = scene_.trajectory;
  const double s = smoothstep(t / std::max(duration(), 1e-9));
  Vector3d p = path_point(tr, s);
  // Hand tremor: three incommensurate sinusoids, seeded phases.
  const double w = 2 * std::numbers::pi * tr.tremor_hz;
  const double a = tr.tremor_mm * 1e-3;
  p += a * Vector3d(std::sin(w * t + tremor_phase_.x()), std::sin(1.31 * w * t + tremor_phase_.y()),
                    std::sin(0.77 * w * t + tremor_phase_.z()));
  return p;
}

CameraPose Simulator::pose_at(double t) const {
  const Trajectory& tr = scene_.trajectory;
  CameraPose pose;
  pose.position = position_at(t);
  Matrix3d r = look_at(pose.position, tr.look_at);
  const double roll =
      tr.roll_deg * kDeg * std::sin(2 * std::numbers::pi * t / std::max(tr.roll_period_s, 1e-3));
  // Pitch about the camera x axis, roll about its optical axis (both in the camera frame).
  r = r * Eigen::AngleAxisd(-tr.pitch_deg * kDeg, Vector3d::UnitX()).toRotationMatrix() *
      Eigen::AngleAxisd(roll, Vector3d::UnitZ()).toRotationMatrix();
  pose.rotation = r;
  return pose;
}

ImuSample Simulator::imu_at(double t, std::uint64_t frame_seed) const {
  constexpr double h = 1e-3;
  const Vector3d accel_w =
      (position_at(t + h) - 2 * position_at(t) + position_at(t - h)) / (h * h);
  // Specific force: what an accelerometer measures; at rest it points up.
  const Vector3d f_w = accel_w + Vector3d(0, 0, kGravity);
  const CameraPose pose = pose_at(t);
  Matrix3d imu_to_cam;
  for (int i = 0; i < 9; ++i) imu_to_cam(i / 3, i % 3) = camera_.imu.imu_to_camera[i];
  const Vector3d f_c = pose.rotation.transpose() * f_w;
  const Vector3d f_i = imu_to_cam.transpose() * f_c;
  // Angular velocity from the change of orientation over [t - h, t + h].
  const Matrix3d dr = pose_at(t - h).rotation.transpose() * pose_at(t + h).rotation;
  const Eigen::AngleAxisd aa(dr);
  const Vector3d w_c = aa.axis() * aa.angle() / (2 * h);
  const Vector3d w_i = imu_to_cam.transpose() * w_c;
  std::mt19937_64 rng(mix(frame_seed, 0x1A));
  std::normal_distribution<double> an(0, camera_.imu.accel_noise_std), gn(0, camera_.imu.gyro_noise_std);
  ImuSample s;
  s.stamp = t;
  s.accel = to_array(f_i + accel_bias_ + Vector3d(an(rng), an(rng), an(rng)));
  s.gyro = to_array(w_i + gyro_bias_ + Vector3d(gn(rng), gn(rng), gn(rng)));
  s.has_gyro = true;
  s.imu_to_camera = camera_.imu.imu_to_camera;
  return s;
}

void Simulator::add_noise(const NoiseModel& m, const Scene& scene, const IdealRender& ideal,
                          std::uint64_t seed, int frame, DepthFrame& out) {
  const int w = ideal.width, h = ideal.height;
  const std::size_t n = static_cast<std::size_t>(w) * h;
  const CameraIntrinsics& cam = out.camera;
  out.depth.assign(n, 0.0f);
  out.flags.assign(n, kPixelValid);
  std::mt19937_64 rng(mix(seed, 0x5EED0000ull + static_cast<std::uint64_t>(frame)));
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  const double phase = m.wave_drift * frame;
  const double k = 2 * std::numbers::pi / std::max(m.wave_period_px, 1.0);
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      const double z = ideal.depth[i];
      if (ideal.primitive[i] < 0 || z <= 0) {
        out.flags[i] = kPixelNoReturn;
        continue;
      }
      if (z < cam.min_range || z > cam.max_range) {
        out.flags[i] = kPixelOutOfRange;
        continue;
      }
      if (!m.enabled) {
        out.depth[i] = static_cast<float>(z);
        continue;
      }
      // Weak returns: grazing incidence, and more dropouts towards max range.
      const double far = (z - cam.min_range) / (cam.max_range - cam.min_range);
      if (ideal.cos_incidence[i] < m.grazing_cos || uni(rng) < m.far_dropout * far * far * far) {
        out.flags[i] = kPixelLowAmplitude;
        continue;
      }
      if (scene.primitives[ideal.primitive[i]].reflective && uni(rng) < m.reflective_saturation) {
        out.flags[i] = kPixelSaturated;
        continue;
      }
      if (!ideal.shadowed.empty() && ideal.shadowed[i]) {  // the projector does not reach it
        out.flags[i] = kPixelNoReturn;
        continue;
      }
      // Flying pixels: at a depth edge the pixel mixes both surfaces.
      double zi = z;
      double neighbour_far = 0.0;
      for (auto [du, dv] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        const int uu = u + du, vv = v + dv;
        if (uu < 0 || vv < 0 || uu >= w || vv >= h) continue;
        const double zn = ideal.depth[static_cast<std::size_t>(vv) * w + uu];
        if (zn > 0 && zn - z > m.flying_threshold && zn > neighbour_far) neighbour_far = zn;
      }
      if (neighbour_far > 0) {
        if (uni(rng) < m.flying_flagged) {
          out.flags[i] = kPixelFlying;
          continue;
        }
        zi = z + uni(rng) * (neighbour_far - z);
      }
      // Gaussian noise growing with distance, plus the wave-like correlated error.
      const double wave = m.wave_amplitude * std::sin(k * u + phase) * std::cos(0.7 * k * v - 0.5 * phase);
      double zn = zi + m.std_at(z) * gauss(rng) + wave;
      if (m.disparity_step_px > 0 && m.baseline > 0 && zn > 0) {
        // Disparity fB/z comes in steps: depth in steps of about z^2 step / (f B).
        const double fb = cam.fx * m.baseline;
        const double d = std::max(m.disparity_step_px, std::round(fb / zn / m.disparity_step_px) * m.disparity_step_px);
        zn = fb / d;
      }
      out.depth[i] = static_cast<float>(zn);
    }
  }
  if (m.enabled && m.smoothing_px > 0) {
    // Phone LiDAR: a sparse time-of-flight grid upsampled and smoothed. Each
    // valid pixel becomes the mean of the valid pixels around it, across
    // edges too: silhouettes blur into ramps of mixed depths.
    const std::vector<float> src = out.depth;
    const int r = m.smoothing_px;
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * w + u;
        if (out.flags[i] != kPixelValid) continue;
        double sum = 0;
        int cnt = 0;
        for (int dv = -r; dv <= r; ++dv) {
          for (int du = -r; du <= r; ++du) {
            const int uu = u + du, vv = v + dv;
            if (uu < 0 || vv < 0 || uu >= w || vv >= h) continue;
            const std::size_t j = static_cast<std::size_t>(vv) * w + uu;
            if (out.flags[j] != kPixelValid) continue;
            sum += src[j];
            ++cnt;
          }
        }
        out.depth[i] = static_cast<float>(sum / cnt);
      }
    }
  }
}

GroundTruth Simulator::truth_for(const CameraPose& pose, const IdealRender& ideal) const {
  GroundTruth gt;
  gt.mode = scene_.mode;
  gt.target = scene_.target;
  std::vector<int> pixels(scene_.objects.size(), 0);
  for (int p : ideal.primitive)
    if (p >= 0 && scene_.primitives[p].object >= 0) ++pixels[scene_.primitives[p].object];
  if (scene_.support >= 0) {
    // Occlusion: of the pixels whose ray meets the support within range, the
    // share that first meets something else.
    Scene alone;
    alone.primitives = {scene_.primitives[static_cast<std::size_t>(scene_.support)]};
    const CameraIntrinsics& cam = camera_.intrinsics;
    std::size_t seen = 0, hidden = 0;
    for (int v = 0; v < cam.height; ++v) {
      for (int u = 0; u < cam.width; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * cam.width + u;
        if (ideal.primitive[i] == scene_.support) {
          seen += ideal.depth[i] <= cam.max_range;
          continue;
        }
        const Vector3d dir = (pose.rotation * Vector3d((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0)).normalized();
        Hit hit;
        if (cast_ray(alone, pose.position, dir, hit) && hit.t * dir.dot(pose.rotation.col(2)) <= cam.max_range)
          ++hidden;
      }
    }
    gt.support_hidden = seen + hidden == 0 ? -1.0 : static_cast<double>(hidden) / static_cast<double>(seen + hidden);
  }
  const Matrix3d rt = pose.rotation.transpose();
  for (std::size_t k = 0; k < scene_.objects.size(); ++k) {
    if (pixels[k] == 0) continue;  // not in view
    const SceneObject& o = scene_.objects[k];
    if (!o.graded) {
      GroundTruthOther other;
      other.name = o.name;
      other.center = to_array(rt * (o.centroid - pose.position));
      for (int a = 0; a < 3; ++a) other.axes[a] = to_array(rt * o.axes.col(a));
      other.half = to_array(o.half_extents);
      gt.others.push_back(other);
      continue;
    }
    const auto g = grasp_points(o, pose.rotation.col(2));
    GroundTruthObject out;
    out.name = o.name;
    out.visible_pixels = pixels[k];
    out.centroid = to_array(rt * (o.centroid - pose.position));
    out.grasp = {to_array(rt * (g[0] - pose.position)), to_array(rt * (g[1] - pose.position))};
    gt.objects.push_back(out);
  }
  return gt;
}

SimFrame Simulator::frame(int index) const {
  SimFrame f;
  f.stamp = index / camera_.rate_hz;
  f.pose = pose_at(f.stamp);
  IdealRender ideal = render_ideal(scene_, camera_.intrinsics, f.pose);
  const NoiseModel& m = camera_.noise;
  if (m.enabled && m.shadow && m.baseline > 0) mark_shadows(scene_, camera_.intrinsics, f.pose, m.baseline, ideal);
  // Ground truth (visible pixels) from the geometry, before the artefacts.
  f.truth = truth_for(f.pose, ideal);
  if (m.enabled) add_geometric_artefacts(m, camera_.intrinsics, seed_, index, ideal);
  f.depth.camera = camera_.intrinsics;
  f.depth.origin = scene_.file;
  add_noise(camera_.noise, scene_, ideal, seed_, index, f.depth);
  f.imu = imu_at(f.stamp, mix(seed_, static_cast<std::uint64_t>(index)));
  return f;
}

}  // namespace graspflow::sources
