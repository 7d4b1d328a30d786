#include "perception/support.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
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
  Band() = default;
  Band(const Vector2d& m, Vector2d major, Vector2d minor) : mean(m), a(major), b(minor) {
    if (a.x() < 0) a = -a;
    if (b.y() < 0) b = -b;
  }
};
Band band_of(const std::vector<Vector2d>& q) {
  Vector2d mean = Vector2d::Zero();
  for (const auto& p : q) mean += p;
  const auto [major, minor] = detail::principal_axes_2d(q);
  return {mean / static_cast<double>(q.size()), major, minor};
}

// A part in front of the wall: its points in (t, h) and out of the wall (s).
struct Part {
  std::vector<Vector2d> th;
  std::vector<double> s;
  double s_hi = 0;  // its 98 % distance out of the wall
};

// The q-quantile of the points' offsets along `dir` from `band.mean`.
double offset_quantile(const std::vector<Vector2d>& th, const Band& band, const Vector2d& dir, double q) {
  std::vector<double> v;
  v.reserve(th.size());
  for (const auto& p : th) v.push_back(dir.dot(p - band.mean));
  return detail::quantile(v, q);
}

// A part too thick to be a support may be one joined on the grid with what
// stands on it: a board's top seen from above is a band of many points at one
// height, and the jar on it joins it. Its level: the densest window of
// `half` either side along the part's minor axis (bins of half / 2). The
// points within `half` of that level, as a part of their own, or nothing when
// fewer than `min_points` lie there.
std::optional<Part> level_slice(const Part& p, const Band& b, double half, std::size_t min_points) {
  if (!(half > 0) || p.th.size() < min_points) return std::nullopt;
  const double bin = half / 2;
  std::vector<double> off;
  off.reserve(p.th.size());
  double lo = 1e30, hi = -1e30;
  for (const auto& q : p.th) {
    off.push_back(b.b.dot(q - b.mean));
    lo = std::min(lo, off.back()), hi = std::max(hi, off.back());
  }
  const auto bins = static_cast<std::size_t>((hi - lo) / bin) + 1;
  if (bins > kMaxLevelBins) return std::nullopt;
  std::vector<std::size_t> count(bins, 0);
  for (double x : off) ++count[std::min(bins - 1, static_cast<std::size_t>((x - lo) / bin))];
  std::size_t best = 0, best_n = 0;
  for (std::size_t k = 0; k < bins; ++k) {
    std::size_t n = 0;
    for (std::size_t j = k > 2 ? k - 2 : 0; j <= std::min(bins - 1, k + 2); ++j) n += count[j];
    if (n > best_n) best = k, best_n = n;
  }
  const double level = lo + (static_cast<double>(best) + 0.5) * bin;
  Part out;
  for (std::size_t k = 0; k < off.size(); ++k)
    if (std::abs(off[k] - level) <= half) out.th.push_back(p.th[k]), out.s.push_back(p.s[k]);
  if (out.th.size() < min_points) return std::nullopt;
  std::vector<double> s = out.s;
  out.s_hi = detail::quantile(s, 0.98);
  return out;
}

// Bins along a support for its top (m): a few centimetres, so that a board
// of min_span has several and an object's foot covers few.
constexpr double kTopBin = 0.02;

// A support: collinear thin pieces (a board's edge breaks at dropouts),
// their band, its extent along it, its top and underside (offsets along b)
// and how far out of the wall its points lie (median).
struct Support {
  std::vector<Vector2d> th;
  Band band;
  double lo = 0, hi = 0, top = 0, bottom = 0, s_hi = 0, out_median = 0;
  std::vector<double> out;  // its points' distances out of the wall
  // The points' moments: the band follows each piece joined at no cost.
  Vector2d sum = Vector2d::Zero();
  Eigen::Matrix2d outer = Eigen::Matrix2d::Zero();
  void add(const std::vector<Vector2d>& q) {
    for (const auto& p : q) sum += p, outer += p * p.transpose();
    th.insert(th.end(), q.begin(), q.end());
    const double n = static_cast<double>(th.size());
    const Vector2d mean = sum / n;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(outer / n - mean * mean.transpose());
    band = Band(mean, es.eigenvectors().col(1), es.eigenvectors().col(0));
  }
  // Its extent along the band and its top, once the pieces are gathered.
  void finish(double min_span) {
    lo = offset_quantile(th, band, band.a, 0.02), hi = offset_quantile(th, band, band.a, 0.98);
    if (hi - lo < min_span) return;  // too short to be a support: nothing more needed
    bottom = offset_quantile(th, band, band.b, 0.02);
    if (!out.empty()) out_median = detail::quantile(out, 0.5);
    // The top: in bins of kTopBin along the support, the 90 % offset of
    // each, and the median of those: a support's part may run into the foot
    // of what stands on it (a box on a bin's floor, joined on the grid), which
    // raises the top only over the few bins of its width.
    const auto count = static_cast<std::size_t>((hi - lo) / kTopBin) + 1;
    std::vector<std::vector<double>> bins(count);
    for (const auto& p : th) {
      const Vector2d q = p - band.mean;
      const double x = std::clamp((band.a.dot(q) - lo) / kTopBin, 0.0, static_cast<double>(count - 1));
      bins[static_cast<std::size_t>(x)].push_back(band.b.dot(q));
    }
    std::vector<double> tops;
    for (auto& v : bins)
      if (v.size() >= 3) tops.push_back(detail::quantile(v, 0.9));
    top = tops.size() >= 3 ? detail::quantile(tops, 0.5) : offset_quantile(th, band, band.b, 0.98);
  }
};

// The search runs on a grid at most about this wide: a board's edge is
// found at 160x120, and a 1280x720 camera's grid would cost 50 times more.
constexpr int kSearchWidth = 200;

// Every stride-th pixel of every stride-th row, with its wall-inlier flag.
PointCloud decimated(const PointCloud& c, int stride, const std::vector<std::uint8_t>& mask,
                     std::vector<std::uint8_t>& mask_out) {
  PointCloud d;
  d.width = c.width / stride, d.height = c.height / stride;
  d.camera = c.camera;  // of the decimated grid, as cloud_from_depth's stride gives it
  d.camera.width = d.width, d.camera.height = d.height;
  d.camera.fx /= stride, d.camera.fy /= stride, d.camera.cx /= stride, d.camera.cy /= stride;
  d.max_depth = c.max_depth;
  d.min_depth = c.min_depth;
  d.points.resize(static_cast<std::size_t>(d.width) * static_cast<std::size_t>(d.height));
  mask_out.assign(d.points.size(), 0);
  for (int v = 0; v < d.height; ++v)
    for (int u = 0; u < d.width; ++u) {
      const auto from = static_cast<std::size_t>(v * stride) * static_cast<std::size_t>(c.width) +
                        static_cast<std::size_t>(u * stride);
      const auto to = static_cast<std::size_t>(v) * static_cast<std::size_t>(d.width) + static_cast<std::size_t>(u);
      d.points[to] = c.points[from];
      mask_out[to] = mask[from];
      if (d.is_valid(static_cast<int>(to))) d.valid.push_back(static_cast<int>(to));
    }
  return d;
}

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
  // The search's grid (decimated for a large camera; counts scale back by stride^2).
  const int stride = std::max(1, c.width / kSearchWidth);
  PointCloud small;
  std::vector<std::uint8_t> small_mask;
  if (stride > 1) small = decimated(c, stride, wall.inlier_mask, small_mask);
  const PointCloud& grid = stride > 1 ? small : c;
  const std::vector<std::uint8_t>& on_wall = stride > 1 ? small_mask : wall.inlier_mask;
  // The front points (seeds), each with its place in the wall's frame,
  // computed once: the grid index of a seed maps to its entry.
  std::vector<std::uint8_t> front(grid.points.size(), 0);
  std::vector<int> seeds, seed_of(grid.points.size(), -1);
  std::vector<Vector2d> seed_th;
  std::vector<double> seed_s;
  for (int i : grid.valid) {
    if (on_wall[static_cast<std::size_t>(i)]) continue;
    const Vector3d q = at(grid, i);
    const double s = f.s(q);
    if (s <= band || s > o.max_protrusion) continue;
    front[static_cast<std::size_t>(i)] = 1;
    seed_of[static_cast<std::size_t>(i)] = static_cast<int>(seeds.size());
    seeds.push_back(i), seed_th.push_back(f.th(q)), seed_s.push_back(s);
  }
  if (seeds.empty()) return std::nullopt;
  std::vector<Part> parts;
  // Pieces as small as min_piece_points: a board's edge seen from a little
  // above is a line a few pixels high that dropouts and the veil filter (a
  // grazing top) break into short runs; only a support gathers them.
  const auto piece = static_cast<std::size_t>(std::min(o.min_piece_points, o.min_points));
  for (auto& comp : grid_components(grid, front, o.max_gap, piece, &seeds)) {
    Part p;
    for (int i : comp) {
      const auto j = static_cast<std::size_t>(seed_of[static_cast<std::size_t>(i)]);
      p.th.push_back(seed_th[j]), p.s.push_back(seed_s[j]);
    }
    std::vector<double> s = p.s;
    p.s_hi = detail::quantile(s, 0.98);
    parts.push_back(std::move(p));
  }
  // Thin pieces running along the wall within max_tilt_deg of level (gravity's
  // own error: a hand's tremor tilts it by several degrees), joined when one
  // lies on the other's band.
  std::vector<Support> supports;
  std::vector<std::size_t> order(parts.size());
  for (std::size_t k = 0; k < parts.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t x, std::size_t y) { return parts[x].th.size() > parts[y].th.size(); });
  auto thick = [&](const Part& p, const Band& b) {
    return offset_quantile(p.th, b, b.b, 0.98) - offset_quantile(p.th, b, b.b, 0.02) > o.max_thickness;
  };
  for (std::size_t k : order) {
    std::optional<Part> slice;  // of a thick part: its densest level
    const Part* pp = &parts[k];
    if (pp->th.size() < 3) continue;
    Band b = band_of(pp->th);
    if (b.a.x() < max_tilt) continue;
    if (thick(*pp, b)) {
      slice = level_slice(*pp, b, band, static_cast<std::size_t>(o.min_points));
      if (!slice) continue;
      pp = &*slice;
      b = band_of(pp->th);
      if (b.a.x() < max_tilt || thick(*pp, b)) continue;
    }
    const Part& p = *pp;
    int joined = -1;
    for (std::size_t g = 0; g < supports.size() && joined < 0; ++g) {
      const Band& gb = supports[g].band;
      if (std::abs(gb.b.dot(b.mean - gb.mean)) <= o.max_thickness / 2 + tol && std::abs(gb.a.dot(b.a)) >= max_tilt)
        joined = static_cast<int>(g);
    }
    if (joined < 0) joined = static_cast<int>(supports.size()), supports.emplace_back();
    Support& g = supports[static_cast<std::size_t>(joined)];
    g.add(p.th);
    g.s_hi = std::max(g.s_hi, p.s_hi);
    g.out.insert(g.out.end(), p.s.begin(), p.s.end());
  }
  for (Support& g : supports) g.finish(o.min_span);
  // What stands on a support: the front points above its top by more than
  // the band (its own surface's noise; a board's top seen from above joins
  // what stands on it on the grid, as a table does), over it along the wall,
  // split again into parts; a part stands on it when its foot is within
  // base_tolerance of that cut and it rises higher.
  int best = -1;
  std::size_t best_points = 0, best_objects = 0;
  double best_reach = 0;  // how far out of the wall what stands on it reaches
  std::vector<std::uint8_t> above(grid.points.size(), 0);
  for (std::size_t k = 0; k < supports.size(); ++k) {
    const Support& sp = supports[k];
    if (sp.hi - sp.lo < o.min_span) continue;
    // It stands out of the wall: half its points twice the wall's inlier band
    // out at least (a board reaches out, its top seen back to the wall; what
    // the depth noise's tail puts in front of a wall, around a keypad's keys,
    // stays near the band).
    if (sp.out.empty() || sp.out_median < 2 * band) continue;
    auto height = [&](const Vector2d& th) { return sp.band.b.dot(th - sp.band.mean) - sp.top; };
    auto along = [&](const Vector2d& th) { return sp.band.a.dot(th - sp.band.mean); };
    std::vector<int> kept;
    for (std::size_t j = 0; j < seeds.size(); ++j) {
      const double h = height(seed_th[j]), a = along(seed_th[j]);
      const bool on = h > band && h <= o.max_protrusion && a >= sp.lo - tol && a <= sp.hi + tol;
      above[static_cast<std::size_t>(seeds[j])] = on;
      if (on) kept.push_back(seeds[j]);
    }
    // Under what stands on it is the support alone: a part whose footprint
    // has points below the support's underside (within max_thickness of it)
    // goes on below it, as a lever's rose does below its bar.
    // Points under its underside, by where they lie along it, with how far
    // out of the wall: only those no farther out than the part count against
    // it (a board's front face, which its pieces may not hold when it joined
    // other parts on the grid, lies in front of what stands on the board).
    const double underside = sp.bottom - sp.top;
    std::vector<std::pair<double, double>> under;  // (along, out of the wall)
    for (std::size_t j = 0; j < seeds.size(); ++j) {
      const double h = height(seed_th[j]);
      if (h < underside - tol && h >= underside - tol - o.max_thickness)
        under.emplace_back(along(seed_th[j]), seed_s[j]);
    }
    std::sort(under.begin(), under.end());
    std::size_t points = 0, objects = 0;
    double reach = sp.s_hi;
    for (const auto& comp : grid_components(grid, above, o.max_gap, static_cast<std::size_t>(o.min_points), &kept)) {
      std::vector<double> h, a, s;
      Vector3d mean = Vector3d::Zero();
      for (int i : comp) {
        const auto j = static_cast<std::size_t>(seed_of[static_cast<std::size_t>(i)]);
        h.push_back(height(seed_th[j])), a.push_back(along(seed_th[j])), s.push_back(seed_s[j]);
        mean += at(grid, i);
      }
      const double base = detail::quantile(h, 0.02), rise = detail::quantile(h, 0.98);
      const double mid = detail::quantile(a, 0.5);
      if (o.max_distance > 0 && (mean / static_cast<double>(comp.size())).norm() > o.max_distance) continue;
      // Its base is its lowest grid row clear of the band: up to one grid
      // step (the pixel's footprint at its range) above where it stands.
      const Vector3d centre = mean / static_cast<double>(comp.size());
      const double step = grid.camera.fy > 0 ? std::abs(centre.z()) / grid.camera.fy : 0.0;
      if (base > band + tol + step || rise <= band + tol || mid < sp.lo || mid > sp.hi) continue;
      const double a_lo = detail::quantile(a, 0.1), a_hi = detail::quantile(a, 0.9);
      // What stands on a support is narrower than it: a part along 90 % of
      // it (its 10-90 % spread, 80 % of its extent, over 72 % of the
      // support's) is the support's own edge, a board's lip or its front
      // seen from below, which the top's noise lifts over its top.
      if (a_hi - a_lo >= 0.72 * (sp.hi - sp.lo)) continue;
      const double reach_out = detail::quantile(s, 0.9) + tol;
      std::size_t below = 0;
      for (auto it = std::lower_bound(under.begin(), under.end(), std::pair{a_lo, -1e30});
           it != under.end() && it->first <= a_hi; ++it)
        below += it->second <= reach_out;
      if (10 * below > comp.size()) continue;
      // ... and it stands out of the wall as the support does (not the depth
      // noise's tail in front of a door).
      if (detail::quantile(s, 0.5) < 2 * band) continue;
      points += comp.size(), ++objects;
      reach = std::max(reach, detail::quantile(s, 0.98));
    }
    for (int i : kept) above[static_cast<std::size_t>(i)] = 0;
    if (points > best_points)
      best = static_cast<int>(k), best_points = points, best_objects = objects, best_reach = reach;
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
  // The support's own points, on the full grid: in front of the wall, over
  // its extent along it and as far out as it or what stands on it reaches
  // (a board's front may have joined its objects on the grid), from
  // max_thickness below its top to the band above it. Not its pieces' every
  // point: a piece may run into the foot of what stands on it (a box on a
  // bin's floor, joined on the grid), which stays for the analyser.
  std::size_t own = 0;
  for (int i : c.valid) {
    const auto k = static_cast<std::size_t>(i);
    if (wall.inlier_mask[k]) continue;
    const Vector3d q = at(c, i);
    const double s = f.s(q), h = normal.dot(q) + p.d;
    if (s <= band || s > best_reach + tol || h > band || h < -o.max_thickness) continue;
    const double along = sp.band.a.dot(f.th(q) - sp.band.mean);
    if (along < sp.lo - tol || along > sp.hi + tol) continue;
    p.inlier_mask[k] = 1, ++own;
  }
  p.inliers = wall.inliers + own;
  const std::size_t total = wall.inliers + wall.outliers;
  p.outliers = total > p.inliers ? total - p.inliers : 0;
  p.orientation = Orientation::kHorizontal;
  p.angle_to_gravity_deg = std::acos(std::clamp(normal.dot(up.normalized()), -1.0, 1.0)) * 180.0 / std::numbers::pi;
  const double width = sp.hi - sp.lo, depth = best_reach;
  p.span = {std::max(width, depth), std::min(width, depth)};
  p.curvature = 0;
  p.band = wall.band;
  p.enough_points = wall.enough_points;
  best_points *= static_cast<std::size_t>(stride * stride);  // full-grid points
  out.supported_points = best_points;
  out.objects = best_objects;
  out.explained = p.inliers + best_points;
  return out;
}

}  // namespace graspflow::perception
