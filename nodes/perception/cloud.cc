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
  c.max_depth = static_cast<float>(o.max_range);
  c.points.assign(static_cast<std::size_t>(c.width) * c.height, {kNaN, kNaN, kNaN});
  c.valid.reserve(c.points.size());
  const bool has_flags = f.flags.size() == f.depth.size();
  for (int v = 0, cv = 0; v < k.height; v += stride, ++cv) {
    for (int u = 0, cu = 0; u < k.width; u += stride, ++cu) {
      const std::size_t i = static_cast<std::size_t>(v) * k.width + u;
      const float z = f.depth[i];
      if (!(z > 0) || !std::isfinite(z) || (has_flags && f.flags[i] != kPixelValid)) continue;
      if (z < o.min_range || z > o.max_range) continue;
      const int j = cv * c.width + cu;
      c.points[j] = {static_cast<float>((u - k.cx) / k.fx * z),
                     static_cast<float>((v - k.cy) / k.fy * z), z};
      c.valid.push_back(j);
    }
  }
  return c;
}

void CloudOptions::visit(ParamVisitor& v) {
  v.field("min_range", min_range, "drop points nearer than this (m)", Limits::at_least(0));
  v.field("max_range", max_range, "drop points farther than this (m)", Limits::at_least(0));
  v.field("stride", stride, "keep every n-th pixel in u and v (decimation)", Limits::range(1, 16));
}

}  // namespace graspflow::perception
