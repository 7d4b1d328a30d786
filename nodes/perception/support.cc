#include "perception/support.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <random>
#include <stdexcept>

#include "perception/detail.h"
#include "perception/grid.h"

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

namespace graspflow::perception {

void BaseSupportOptions::visit(ParamVisitor& v) {
  v.field("bases", enabled,
          "infer a support seen edge-on in front of a vertical plane from what stands on it (a "
          "shelf's board at eye level): a thin, wide part whose top is another part's base");
  v.field("base_max_protrusion", max_protrusion, "... looking this far in front of the wall (m)",
          Limits::range(0.01, 5.0));
  v.field("base_max_gap", max_gap, "... grid neighbours farther apart split parts (m)",
          Limits::range(0.001, 0.5));
  v.field("base_min_points", min_points, "... parts with fewer points say nothing",
          Limits::at_least(1));
  v.field("base_min_piece_points", min_piece_points,
          "... the support's edge may break into pieces this small (dropouts, a grazing top)",
          Limits::at_least(3));
  v.field("base_max_thickness", max_thickness,
          "... the support's part spans at most this in height (m)", Limits::range(0.001, 1.0));
  v.field("base_min_span", min_span, "... and at least this along the wall (m)",
          Limits::range(0.0, 10.0));
  v.field("base_tolerance", base_tolerance,
          "... an object's base lies within this of the support's top (m); 0 = the wall's inlier band",
          Limits::range(0.0, 0.2));
  v.field("base_max_distance", max_distance,
          "... objects standing on it within this of the camera (m; out of reach beyond)",
          Limits::range(0.0, 20.0));
  v.field("base_max_tilt_deg", max_tilt_deg,
          "... the support runs level within this (deg: gravity's error; its plane is fitted to "
          "its top line and the wall)",
          Limits::range(0.0, 45.0));
}

namespace {

// The wall's frame: t along it horizontally, h up it, s out of it (towards
// the camera); orthonormal, with gravity's up made parallel to the wall.
struct WallFrame {
  Vector3d along, up, n;
  double d = 0;
  Vector2d th(const Vector3d& p) const { return {along.dot(p), up.dot(p)}; }
  double s(const Vector3d& p) const { return n.dot(p) + d; }
};

// A straight band in the wall's (t, h) coordinates: a part's principal
// direction `a` (t > 0) and its normal `b` (h > 0), about `mean`.
struct Band {
  Vector2d mean = Vector2d::Zero(), a{1, 0}, b{0, 1};
};
Band band_of(const std::vector<Vector2d>& q) {
  Band out;
  for (const auto& p : q) out.mean += p;
  out.mean /= static_cast<double>(q.size());
  auto [major, minor] = detail::principal_axes_2d(q);
  if (major.x() < 0) major = -major;
  if (minor.y() < 0) minor = -minor;
  out.a = major, out.b = minor;
  return out;
}

// A part in front of the wall: its points and what places it.
struct Part {
  std::vector<int> pixels;
  std::vector<Vector2d> th;
  double s_mid = 0, s_hi = 0;  // out of the wall
  double range = 0;            // of its mean from the camera
};

// The q-quantile of the points' offsets along `dir` from `band.mean`.
double offset_quantile(const std::vector<Vector2d>& th, const Band& band, const Vector2d& dir, double q) {
  std::vector<double> v;
  v.reserve(th.size());
  for (const auto& p : th) v.push_back(dir.dot(p - band.mean));
  return detail::quantile(v, q);
}

// Bins along a support for its top (m): a few centimetres, so that a board
// of min_span has several and an object's foot covers few.
constexpr double kTopBin = 0.02;

// A support: collinear thin pieces (a board's edge breaks at dropouts),
// their band, its extent along it and its top (offset along b).
struct Support {
  std::vector<std::size_t> pieces;
  std::vector<Vector2d> th;
  Band band;
  double lo = 0, hi = 0, top = 0, s_hi = 0;
  std::size_t points = 0;
  void refit() {
    band = band_of(th);
    lo = offset_quantile(th, band, band.a, 0.02), hi = offset_quantile(th, band, band.a, 0.98);
    // The top: in bins of kTopBin along the support, the 90 % offset of
    // each, and the median of those: a support's part may run into the foot
    // of what stands on it (a box on a bin's floor, joined on the grid), which
    // raises the top only over the few bins of its width.
    std::map<long, std::vector<double>> bins;
    for (const auto& p : th) {
      const Vector2d q = p - band.mean;
      bins[std::lround(std::floor(band.a.dot(q) / kTopBin))].push_back(band.b.dot(q));
    }
    std::vector<double> tops;
    for (auto& [k, v] : bins)
      if (v.size() >= 3) tops.push_back(detail::quantile(v, 0.9));
    top = tops.size() >= 3 ? detail::quantile(tops, 0.5) : offset_quantile(th, band, band.b, 0.98);
  }
};

}  // namespace

std::optional<BaseSupport> find_base_support(const PointCloud& c, const PlaneEstimate& wall, const Vector3d& up,
                                             const BaseSupportOptions& o) {
  if (!o.enabled || !wall.found || wall.inlier_mask.size() != c.points.size()) return std::nullopt;
  WallFrame f;
  f.n = Vector3d(wall.normal[0], wall.normal[1], wall.normal[2]).normalized();
  f.d = wall.d;
  if (f.d < 0) f.n = -f.n, f.d = -f.d;  // the camera's side of the wall is in front
  f.up = up - up.dot(f.n) * f.n;
  if (f.up.norm() < 0.5) return std::nullopt;  // not a wall: its normal is within 30 deg of up
  f.up.normalize();
  f.along = f.up.cross(f.n);
  const double band = wall.band > 0 ? wall.band : 1e-3;
  const double tol = o.base_tolerance > 0 ? o.base_tolerance : band;
  const double max_tilt = std::cos(o.max_tilt_deg * std::numbers::pi / 180.0);
  std::vector<std::uint8_t> front(c.points.size(), 0);
  std::vector<int> seeds;
  for (int i : c.valid) {
    if (wall.inlier_mask[static_cast<std::size_t>(i)]) continue;
    const double s = f.s(at(c, i));
    if (s > band && s <= o.max_protrusion) front[static_cast<std::size_t>(i)] = 1, seeds.push_back(i);
  }
  if (seeds.empty()) return std::nullopt;
  std::vector<Part> parts;
  // Pieces as small as min_piece_points: a board's edge seen from a little
  // above is a line a few pixels high that dropouts and the veil filter (a
  // grazing top) break into short runs; only a support gathers them.
  const auto piece = static_cast<std::size_t>(std::min(o.min_piece_points, o.min_points));
  for (auto& comp : grid_components(c, front, o.max_gap, piece, &seeds)) {
    Part p;
    std::vector<double> s;
    Vector3d mean = Vector3d::Zero();
    for (int i : comp) {
      const Vector3d q = at(c, i);
      p.th.push_back(f.th(q)), s.push_back(f.s(q)), mean += q;
    }
    p.range = (mean / static_cast<double>(comp.size())).norm();
    p.s_mid = detail::quantile(s, 0.5), p.s_hi = detail::quantile(s, 0.98);
    p.pixels = std::move(comp);
    parts.push_back(std::move(p));
  }
  // Thin pieces running along the wall within max_tilt_deg of level (gravity's
  // own error: a hand's tremor tilts it by several degrees), joined when one
  // lies on the other's band.
  std::vector<Support> supports;
  std::vector<int> support_of(parts.size(), -1);
  std::vector<std::size_t> order(parts.size());
  for (std::size_t k = 0; k < parts.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return parts[x].th.size() > parts[y].th.size(); });
  for (std::size_t k : order) {
    const Part& p = parts[k];
    if (p.th.size() < 3) continue;
    const Band b = band_of(p.th);
    if (b.a.x() < max_tilt) continue;
    const double thick = offset_quantile(p.th, b, b.b, 0.98) - offset_quantile(p.th, b, b.b, 0.02);
    if (thick > o.max_thickness) continue;
    int joined = -1;
    for (std::size_t g = 0; g < supports.size() && joined < 0; ++g) {
      const Band& gb = supports[g].band;
      if (std::abs(gb.b.dot(b.mean - gb.mean)) <= o.max_thickness / 2 + tol && std::abs(gb.a.dot(b.a)) >= max_tilt)
        joined = static_cast<int>(g);
    }
    if (joined < 0) joined = static_cast<int>(supports.size()), supports.emplace_back();
    Support& g = supports[static_cast<std::size_t>(joined)];
    g.pieces.push_back(k);
    g.th.insert(g.th.end(), p.th.begin(), p.th.end());
    g.s_hi = std::max(g.s_hi, p.s_hi);
    g.points += p.th.size();
    g.refit();
    support_of[k] = joined;
  }
  // What stands on a support rises from its top, over it along the wall, no
  // farther out than its front edge.
  int best = -1;
  std::size_t best_points = 0, best_objects = 0;
  for (std::size_t g = 0; g < supports.size(); ++g) {
    const Support& sp = supports[g];
    if (sp.hi - sp.lo < o.min_span) continue;
    std::size_t points = 0, objects = 0;
    for (std::size_t j = 0; j < parts.size(); ++j) {
      const Part& q = parts[j];
      if (support_of[j] == static_cast<int>(g) || q.th.size() < static_cast<std::size_t>(o.min_points)) continue;
      const double base = offset_quantile(q.th, sp.band, sp.band.b, 0.02);
      const double rise = offset_quantile(q.th, sp.band, sp.band.b, 0.98);
      const double mid = offset_quantile(q.th, sp.band, sp.band.a, 0.5);
      if (std::abs(base - sp.top) > tol || rise <= sp.top + tol) continue;
      if (mid < sp.lo || mid > sp.hi || q.s_mid > sp.s_hi + tol) continue;
      if (o.max_distance > 0 && q.range > o.max_distance) continue;
      points += q.th.size(), ++objects;
    }
    if (points > best_points) best = static_cast<int>(g), best_points = points, best_objects = objects;
  }
  if (best < 0) return std::nullopt;
  const Support& sp = supports[static_cast<std::size_t>(best)];
  // The support's plane holds its top line and the wall's normal.
  const Vector3d line = sp.band.a.x() * f.along + sp.band.a.y() * f.up;
  Vector3d normal = f.n.cross(line).normalized();
  if (normal.dot(f.up) < 0) normal = -normal;
  const Vector2d top = sp.band.mean + sp.top * sp.band.b;
  const Vector3d on_top = top.x() * f.along + top.y() * f.up - f.d * f.n;  // s = 0: at the wall
  BaseSupport out;
  PlaneEstimate& p = out.plane;
  p.found = true;
  p.from_bases = true;
  p.normal = arr(normal);
  p.d = -normal.dot(on_top);
  p.inlier_mask = wall.inlier_mask;
  // The support's own points: those of its pieces within the wall's band of
  // its top; a piece may run into the foot of what stands on it (a box on a
  // bin's floor, joined on the grid), which stays for the analyser.
  std::size_t own = 0;
  for (std::size_t k : sp.pieces)
    for (int i : parts[k].pixels)
      if (normal.dot(at(c, i)) + p.d <= band) p.inlier_mask[static_cast<std::size_t>(i)] = 1, ++own;
  p.inliers = wall.inliers + own;
  const std::size_t total = wall.inliers + wall.outliers;
  p.outliers = total > p.inliers ? total - p.inliers : 0;
  p.orientation = Orientation::kHorizontal;
  p.angle_to_gravity_deg = std::acos(std::clamp(normal.dot(up.normalized()), -1.0, 1.0)) * 180.0 / std::numbers::pi;
  const double width = sp.hi - sp.lo, depth = sp.s_hi;
  p.span = {std::max(width, depth), std::min(width, depth)};
  p.curvature = 0;
  p.band = wall.band;
  p.enough_points = wall.enough_points;
  out.supported_points = best_points;
  out.objects = best_objects;
  out.explained = p.inliers + best_points;
  return out;
}

}  // namespace graspflow::perception
