#include "perception/cloud.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

#include "perception/detail.h"

namespace graspflow::perception {

using Eigen::Vector2d;
using Eigen::Vector3d;
using detail::arr;
using detail::at;

namespace {
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// Points in a depth jump: for a neighbour pair on opposite sides, both
// segments to them run within `deg` of the viewing ray and each spans, along
// the ray, at least `jump` x the point's distance and 3 standard deviations of
// the difference of two neighbouring readings (DepthNoise::difference: 3 sqrt 2
// sigma(z) for independent pixels, less where the camera smooths its depth,
// when the camera's noise is known): more than noise and quantization make
// between neighbours on a surface, so that a noise spike is not taken for a
// jump.
void drop_veil_points(PointCloud& c, double deg, double jump) {
  // Squared forms: |d.p| >= J |p| (the jump, tested first: most neighbours
  // on a surface fail it at once) and (d.p)^2 >= cos^2 |d|^2 |p|^2 (the angle).
  const auto cos2 = static_cast<float>(std::pow(std::cos(deg * std::numbers::pi / 180.0), 2));
  const DepthNoise noise = c.camera.noise;
  const int w = c.width, h = c.height;
  auto along_ray = [&](const std::array<float, 3>& p, float p2, float min_dot, int j) {
    const auto& q = c.points[j];
    if (!std::isfinite(q[2])) return false;
    const float dx = q[0] - p[0], dy = q[1] - p[1], dz = q[2] - p[2];
    const float dot = dx * p[0] + dy * p[1] + dz * p[2];
    if (std::abs(dot) < min_dot) return false;
    return dot * dot >= cos2 * (dx * dx + dy * dy + dz * dz) * p2;
  };
  std::vector<int> drop;
  for (int v = 0; v < h; ++v) {  // by rows: no division per point
    for (int u = 0; u < w; ++u) {
      const int i = v * w + u;
      const auto& p = c.points[i];
      if (!std::isfinite(p[2])) continue;
      const float p2 = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
      const float r = std::sqrt(p2);
      double j = jump * r;
      if (noise.known()) j = std::max(j, 3.0 * noise.difference(p[2]));
      const auto min_dot = static_cast<float>(j) * r;
      const bool across = u > 0 && u + 1 < w && along_ray(p, p2, min_dot, i - 1) && along_ray(p, p2, min_dot, i + 1);
      const bool down = !across && v > 0 && v + 1 < h && along_ray(p, p2, min_dot, i - w) &&
                        along_ray(p, p2, min_dot, i + w);
      if (across || down) drop.push_back(i);
    }
  }
  if (drop.empty()) return;
  for (int i : drop) c.points[i] = {kNaN, kNaN, kNaN};
  std::erase_if(c.valid, [&](int i) { return !std::isfinite(c.points[i][2]); });
}

}  // namespace

PointCloud cloud_from_depth(const DepthFrame& f, const CloudOptions& o) {
  const int stride = std::max(1, o.stride);
  const CameraIntrinsics& k = f.camera;
  PointCloud c;
  c.width = (k.width + stride - 1) / stride;
  c.height = (k.height + stride - 1) / stride;
  c.camera = k;
  c.camera.width = c.width;
  c.camera.height = c.height;
  c.camera.fx = k.fx / stride;
  c.camera.fy = k.fy / stride;
  c.camera.cx = k.cx / stride;
  c.camera.cy = k.cy / stride;
  const double max_range = o.max_range > 0 ? o.max_range
                          : k.max_range > 0  ? k.max_range
                                             : std::numeric_limits<double>::infinity();
  c.max_depth = static_cast<float>(max_range);
  c.min_depth = static_cast<float>(std::max(o.min_range, k.min_range));
  c.points.assign(static_cast<std::size_t>(c.width) * c.height, {kNaN, kNaN, kNaN});
  c.valid.reserve(c.points.size());
  const bool has_flags = f.flags.size() == f.depth.size();
  for (int v = 0, cv = 0; v < k.height; v += stride, ++cv) {
    for (int u = 0, cu = 0; u < k.width; u += stride, ++cu) {
      const std::size_t i = static_cast<std::size_t>(v) * k.width + u;
      const float z = f.depth[i];
      if (!(z > 0) || !std::isfinite(z) || (has_flags && f.flags[i] != kPixelValid)) continue;
      if (z < o.min_range || z > max_range) continue;
      const int j = cv * c.width + cu;
      c.points[j] = {static_cast<float>((u - k.cx) / k.fx * z),
                     static_cast<float>((v - k.cy) / k.fy * z), z};
      c.valid.push_back(j);
    }
  }
  if (o.veil_deg > 0) drop_veil_points(c, o.veil_deg, o.veil_min_jump);
  return c;
}

void CloudOptions::visit(ParamVisitor& v) {
  v.field("min_range", min_range, "drop points nearer than this (m)", Limits::at_least(0));
  v.field("max_range", max_range,
          "drop points farther than this (m); 0 = the camera's max_range (its camera file or the "
          "recording's camera.yaml)",
          Limits::at_least(0));
  v.field("stride", stride, "keep every n-th pixel in u and v (decimation)", Limits::range(1, 16));
  v.field("veil_deg", veil_deg,
          "drop mixed pixels: a point whose neighbours on both sides lie within this angle of its "
          "viewing ray sits in a depth jump (flying pixels, stereo streaks, smoothed edges; deg, 0 = keep)",
          Limits::range(0, 45));
  v.field("veil_min_jump", veil_min_jump,
          "... and each neighbour at least this share of the depth away along the ray (noise and "
          "quantization between neighbours on a surface stay below: a Kinect v1's disparity step is "
          "1.6 % of the depth at 5 m)",
          Limits::range(0, 1));
}

}  // namespace graspflow::perception
