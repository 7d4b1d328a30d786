#include "perception/grid.h"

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
constexpr int kMaxHolePx = 16;  ///< grid_components' bridge_holes looks at most this far
}  // namespace

std::vector<std::vector<int>> grid_components(const PointCloud& c, const std::vector<std::uint8_t>& mask,
                                              double max_gap, std::size_t min_points,
                                              const std::vector<int>* seeds, bool bridge_holes) {
  if (c.width <= 0 || c.height <= 0 || c.points.size() != static_cast<std::size_t>(c.width) * c.height)
    throw std::invalid_argument("grid_components: the cloud is not organized (width x height points)");
  std::vector<int> label(c.points.size(), -1);
  std::vector<std::vector<int>> out;
  std::vector<int> stack;
  const float gap2 = static_cast<float>(max_gap * max_gap);
  const double f = std::max(c.camera.fx, c.camera.fy);  // bridge_holes: max_gap in pixels is max_gap f / z
  for (int seed : seeds != nullptr ? *seeds : c.valid) {
    if (!mask[seed] || label[seed] >= 0) continue;
    std::vector<int> comp;
    stack.assign(1, seed);
    label[seed] = static_cast<int>(out.size());
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      comp.push_back(i);
      const int u = i % c.width, v = i / c.width;
      const auto& p = c.points[i];
      // Pixel j joins when it is in the mask, not yet taken, and within max_gap.
      auto join = [&](int j) {
        if (!mask[j] || label[j] >= 0) return;
        const auto& q = c.points[j];
        const float dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
        if (dx * dx + dy * dy + dz * dz > gap2) return;
        label[j] = label[seed];
        stack.push_back(j);
      };
      for (int dv = -1; dv <= 1; ++dv) {
        for (int du = -1; du <= 1; ++du) {
          const int uu = u + du, vv = v + dv;
          if ((du == 0 && dv == 0) || uu < 0 || vv < 0 || uu >= c.width || vv >= c.height) continue;
          join(vv * c.width + uu);
        }
      }
      if (!bridge_holes) continue;
      // Across a run of pixels without depth: the first pixel with depth along
      // each direction, no farther than max_gap spans in pixels here (a
      // neighbour with depth was tried above; trying it again changes nothing).
      const int reach = f > 0 && p[2] > 0 ? std::min(kMaxHolePx, static_cast<int>(max_gap * f / p[2])) : 0;
      for (int dv = -1; dv <= 1; ++dv) {
        for (int du = -1; du <= 1; ++du) {
          if (du == 0 && dv == 0) continue;
          for (int k = 1; k <= reach; ++k) {
            const int uu = u + du * k, vv = v + dv * k;
            if (uu < 0 || vv < 0 || uu >= c.width || vv >= c.height) break;
            const int j = vv * c.width + uu;
            if (!std::isfinite(c.points[j][2])) continue;  // no depth: look past it
            join(j);
            break;  // the first pixel with depth ends the look
          }
        }
      }
    }
    if (comp.size() >= min_points) {
      out.push_back(std::move(comp));
    } else {
      for (int i : comp) label[i] = -2;  // too small; keep it out of later components
    }
  }
  return out;
}

namespace {
// Separable min (erode) or max (dilate) filter over a square window of
// 2r+1: each pass keeps a running count of set pixels in the window, so it
// costs the same whatever r is. Outside the image counts as empty.
std::vector<std::uint8_t> morph(const std::vector<std::uint8_t>& in, int w, int h, int r, bool take_min) {
  std::vector<std::uint8_t> tmp(in.size()), out(in.size());
  const int window = 2 * r + 1;
  auto pass = [&](const std::vector<std::uint8_t>& src, std::vector<std::uint8_t>& dst, bool rows) {
    const int n = rows ? w : h, lines = rows ? h : w;
    const std::size_t step = rows ? 1 : static_cast<std::size_t>(w);
    for (int l = 0; l < lines; ++l) {
      const std::size_t base = rows ? static_cast<std::size_t>(l) * w : static_cast<std::size_t>(l);
      auto at = [&](int k) { return src[base + static_cast<std::size_t>(k) * step] ? 1 : 0; };
      int count = 0;  // set pixels in [k - r, k + r] inside the line
      for (int j = 0; j <= std::min(n - 1, r); ++j) count += at(j);
      for (int k = 0; k < n; ++k) {
        const bool set = take_min ? count == window : count > 0;
        dst[base + static_cast<std::size_t>(k) * step] = set ? 1 : 0;
        if (k + r + 1 < n) count += at(k + r + 1);
        if (k - r >= 0) count -= at(k - r);
      }
    }
  };
  pass(in, tmp, true);
  pass(tmp, out, false);
  return out;
}
}  // namespace

std::vector<std::uint8_t> erode(const std::vector<std::uint8_t>& m, int w, int h, int r) {
  return r <= 0 ? m : morph(m, w, h, r, true);
}
std::vector<std::uint8_t> dilate(const std::vector<std::uint8_t>& m, int w, int h, int r) {
  return r <= 0 ? m : morph(m, w, h, r, false);
}
}  // namespace graspflow::perception
