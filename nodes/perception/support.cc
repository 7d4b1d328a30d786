#include "perception/support.h"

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
// Height histograms with more bins than this come from a wild outlier.
constexpr std::size_t kMaxLevelBins = 100000;
}  // namespace

std::optional<double> lowest_level(const PointCloud& c, const std::vector<int>& points, const Vector3d& up,
                                   double bin, std::size_t min_points, double contrast) {
  if (points.empty() || !(bin > 0)) return std::nullopt;
  double lo = 1e30, hi = -1e30;
  for (int i : points) {
    const double h = up.dot(at(c, i));
    lo = std::min(lo, h);
    hi = std::max(hi, h);
  }
  const auto bins = static_cast<std::size_t>(std::floor((hi - lo) / bin)) + 1;
  if (bins > kMaxLevelBins) return std::nullopt;  // a wild outlier; no meaningful histogram
  std::vector<double> count(bins, 0.0), sum(bins, 0.0);
  for (int i : points) {
    const double h = up.dot(at(c, i));
    const auto k = std::min(bins - 1, static_cast<std::size_t>((h - lo) / bin));
    count[k] += 1;
    sum[k] += h;
  }
  auto window = [&](long k) {  // bins k-1 .. k+1
    double n = 0;
    for (long j = k - 1; j <= k + 1; ++j)
      if (j >= 0 && j < static_cast<long>(bins)) n += count[static_cast<std::size_t>(j)];
    return n;
  };
  for (long k = 0; k < static_cast<long>(bins); ++k) {
    const double here = window(k);
    if (here < static_cast<double>(min_points)) continue;
    if (count[static_cast<std::size_t>(k)] < std::max(count[static_cast<std::size_t>(std::max(0L, k - 1))],
                                                      count[static_cast<std::size_t>(std::min<long>(bins - 1, k + 1))]))
      continue;  // the peak's own bin
    // Against single bins two away on either side: a wall (or the lower edge
    // of one) has about as many there; a surface, even where a wall rises
    // from it, has far more in its own bin.
    auto at_bin = [&](long j) { return j >= 0 && j < static_cast<long>(bins) ? count[static_cast<std::size_t>(j)] : 0.0; };
    if (count[static_cast<std::size_t>(k)] < contrast * std::max(at_bin(k - 2), at_bin(k + 2))) continue;
    double n = 0, s = 0;
    for (long j = k - 1; j <= k + 1; ++j)
      if (j >= 0 && j < static_cast<long>(bins)) n += count[static_cast<std::size_t>(j)], s += sum[static_cast<std::size_t>(j)];
    return s / n;
  }
  return std::nullopt;
}
}  // namespace graspflow::perception
