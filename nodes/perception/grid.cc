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

std::vector<std::vector<int>> grid_components(const PointCloud& c, const std::vector<std::uint8_t>& mask,
                                              double max_gap, std::size_t min_points,
                                              const std::vector<int>* seeds) {
  if (c.width <= 0 || c.height <= 0 || c.points.size() != static_cast<std::size_t>(c.width) * c.height)
    throw std::invalid_argument("grid_components: the cloud is not organized (width x height points)");
  std::vector<int> label(c.points.size(), -1);
  std::vector<std::vector<int>> out;
  std::vector<int> stack;
  const float gap2 = static_cast<float>(max_gap * max_gap);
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
      for (int dv = -1; dv <= 1; ++dv) {
        for (int du = -1; du <= 1; ++du) {
          const int uu = u + du, vv = v + dv;
          if ((du == 0 && dv == 0) || uu < 0 || vv < 0 || uu >= c.width || vv >= c.height) continue;
          const int j = vv * c.width + uu;
          if (!mask[j] || label[j] >= 0) continue;
          const auto& q = c.points[j];
          const float dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
          if (dx * dx + dy * dy + dz * dz > gap2) continue;
          label[j] = label[seed];
          stack.push_back(j);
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
// Separable min (erode) or max (dilate) filter over a square window.
std::vector<std::uint8_t> morph(const std::vector<std::uint8_t>& in, int w, int h, int r, bool take_min) {
  std::vector<std::uint8_t> tmp(in.size()), out(in.size());
  auto pass = [&](const std::vector<std::uint8_t>& src, std::vector<std::uint8_t>& dst, bool rows) {
    const int n = rows ? w : h, lines = rows ? h : w;
    for (int l = 0; l < lines; ++l) {
      for (int k = 0; k < n; ++k) {
        std::uint8_t acc = take_min ? 1 : 0;
        for (int j = std::max(0, k - r); j <= std::min(n - 1, k + r); ++j) {
          const std::uint8_t v = src[rows ? l * w + j : j * w + l] ? 1 : 0;
          acc = take_min ? std::min(acc, v) : std::max(acc, v);
        }
        // Outside the image counts as empty for erosion.
        if (take_min && (k - r < 0 || k + r > n - 1)) acc = 0;
        dst[rows ? l * w + k : k * w + l] = acc;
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
