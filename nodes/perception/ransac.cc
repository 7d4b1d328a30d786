#include "perception/ransac.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

#include "perception/boxes.h"
#include "perception/detail.h"

namespace graspflow::perception {

using Eigen::Vector2d;
using Eigen::Vector3d;
using detail::arr;
using detail::at;
using detail::principal_axes_2d;

namespace {
// A curvature tile whose inliers span less than this across (relative to
// along) is a strip: a strip says nothing about the bend across it.
constexpr double kMinTileAspect = 0.25;
// A quadric has 6 coefficients; a tile's fit wants at least twice as many points.
constexpr std::size_t kMinQuadricPoints = 12;
}  // namespace

namespace {

// Largest principal curvature (1/m) of points on a plane: the residuals
// h = n.p + d fitted by a quadric h = a u^2 + b uv + c v^2 + e u + f v + g over
// the in-plane coordinates. Flat gives ~0 whatever the noise; the band of a
// cylinder of radius r inside the threshold gives ~1/r. nullopt when the
// points do not span two dimensions.
std::optional<double> quadric_curvature(const std::vector<Vector3d>& pts, const Vector3d& n,
                                        double d, const Vector3d& e1, const Vector3d& e2) {
  using Vector6d = Eigen::Matrix<double, 6, 1>;
  if (pts.size() < kMinQuadricPoints) return std::nullopt;
  Eigen::Matrix<double, 6, 6> ata = Eigen::Matrix<double, 6, 6>::Zero();
  Vector6d atb = Vector6d::Zero();
  const Vector2d ref(e1.dot(pts[0]), e2.dot(pts[0]));
  std::vector<Vector2d> q;
  q.reserve(pts.size());
  for (const Vector3d& p : pts) {
    q.emplace_back(Vector2d(e1.dot(p), e2.dot(p)) - ref);  // well-conditioned sums
    const Vector2d& x = q.back();
    const Vector6d row(x.x() * x.x(), x.x() * x.y(), x.y() * x.y(), x.x(), x.y(), 1.0);
    ata += row * row.transpose();
    atb += row * (n.dot(p) + d);
  }
  // A line of points (a thin strip) says nothing about the bend across it.
  const auto [major, minor] = principal_axes_2d(q);
  double lo = 1e30, hi = -1e30, lo2 = 1e30, hi2 = -1e30;
  for (const auto& x : q) {
    lo = std::min(lo, major.dot(x)), hi = std::max(hi, major.dot(x));
    lo2 = std::min(lo2, minor.dot(x)), hi2 = std::max(hi2, minor.dot(x));
  }
  if (hi2 - lo2 < kMinTileAspect * (hi - lo)) return std::nullopt;
  const Vector6d x = ata.ldlt().solve(atb);
  if (!x.allFinite()) return std::nullopt;
  Eigen::Matrix2d hess;
  hess << 2 * x[0], x[1], x[1], 2 * x[2];
  const Eigen::Vector2d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(hess).eigenvalues();
  return std::max(std::abs(ev[0]), std::abs(ev[1]));
}

// Curvature of a plane's inliers, measured locally: one quadric per image tile
// (by default a 5 x 4 grid of tiles, at most ~128 points each), combined as the median
// weighted by the tiles' inlier counts. Local, so that a curved patch is seen
// even when flat coplanar scraps (a counter's front edge in line with the side
// of a pot) share the plane. Flat planes measure 0.1-2 /m (up to ~6 seen at a
// grazing angle, where the ToF wiggling error ripples them); a pot of radius
// 10 cm measures 7-20.
double plane_curvature(const PointCloud& c, const std::vector<int>& points, const std::vector<std::uint8_t>& mask,
                       const Vector3d& n, double d, const Vector3d& e1, const Vector3d& e2,
                       const RansacOptions& o) {
  const int kCols = std::max(1, o.curvature_tiles_u), kRows = std::max(1, o.curvature_tiles_v);
  const bool organized = c.width > 0 && c.height > 0;  // else one tile
  const auto target = static_cast<std::size_t>(std::max<std::int64_t>(1, o.curvature_tile_points));
  std::vector<std::pair<double, std::size_t>> found;  // curvature, weight
  std::vector<Vector3d> pts;
  if (!organized) {
    std::vector<int> tile;
    for (int i : points)
      if (mask[i]) tile.push_back(i);
    if (static_cast<std::int64_t>(tile.size()) >= o.curvature_min_points) {
      const std::size_t stride = std::max<std::size_t>(1, tile.size() / target);
      for (std::size_t k = 0; k < tile.size(); k += stride) pts.push_back(at(c, tile[k]));
      if (auto k = quadric_curvature(pts, n, d, e1, e2)) found.emplace_back(std::abs(*k), tile.size());
    }
  } else {
    // Inliers per image tile, then each tile thinned on a 2D pixel grid (every
    // s-th column of every s-th row, s from its inlier count), so the sample
    // spans the tile in both directions whatever its width: a stride over the
    // row-major pixel list can land on a few columns only.
    std::vector<std::size_t> count(static_cast<std::size_t>(kCols * kRows), 0);
    for (int i : points) {
      if (!mask[i]) continue;
      const int u = i % c.width, v = i / c.width;
      ++count[static_cast<std::size_t>((v * kRows / c.height) * kCols + u * kCols / c.width)];
    }
    for (int ty = 0; ty < kRows; ++ty) {
      for (int tx = 0; tx < kCols; ++tx) {
        const std::size_t inliers = count[static_cast<std::size_t>(ty * kCols + tx)];
        if (static_cast<std::int64_t>(inliers) < o.curvature_min_points) continue;
        const int s = std::max(1, static_cast<int>(std::sqrt(static_cast<double>(inliers) /
                                                             static_cast<double>(target))));
        // The tile's pixels: those whose tile index formula above gives (tx, ty).
        const int u0 = (tx * c.width + kCols - 1) / kCols, u1 = ((tx + 1) * c.width + kCols - 1) / kCols;
        const int v0 = (ty * c.height + kRows - 1) / kRows, v1 = ((ty + 1) * c.height + kRows - 1) / kRows;
        pts.clear();
        for (int v = (v0 + s - 1) / s * s; v < v1; v += s)
          for (int u = (u0 + s - 1) / s * s; u < u1; u += s)
            if (const int i = v * c.width + u; mask[i]) pts.push_back(at(c, i));
        if (auto k = quadric_curvature(pts, n, d, e1, e2)) found.emplace_back(std::abs(*k), inliers);
      }
    }
  }
  if (found.empty()) return 0.0;
  std::sort(found.begin(), found.end());
  std::size_t total = 0, acc = 0;
  for (const auto& f : found) total += f.second;
  for (const auto& f : found) {
    acc += f.second;
    if (2 * acc >= total) return f.first;
  }
  return found.back().first;
}

}  // namespace

// Refines the plane (n, d) over `points` and fills `out`: least squares over
// the inliers within out.band, the inlier mask and counts, span, curvature.
void finish_plane(const PointCloud& c, const std::vector<int>& points, const RansacOptions& o,
                  const Vector3d& best_n, double best_d, PlaneEstimate& out, bool refine) {
  const double band = out.band;
  const std::size_t n = points.size();
  const auto min_inliers = static_cast<std::size_t>(std::max<std::int64_t>(0, o.min_inliers));
  out.inlier_mask.assign(c.points.size(), 0);
  out.inliers = 0;
  // Refine by least squares on all inliers (moments accumulated in one pass,
  // about a reference point to keep the sums well conditioned), then recount.
  auto refit = [&](const Vector3d& nn0, double dd0, Vector3d& nn1, double& dd1) {
    Vector3d ref = Vector3d::Zero(), sum = Vector3d::Zero();
    Eigen::Matrix3d sq = Eigen::Matrix3d::Zero();
    std::size_t count = 0;
    for (int i : points) {
      const Vector3d p = at(c, i);
      if (std::abs(nn0.dot(p) + dd0) >= band) continue;
      if (count == 0) ref = p;
      const Vector3d q = p - ref;
      sum += q;
      sq += q * q.transpose();
      ++count;
    }
    if (count < 3) return std::size_t{0};
    const Vector3d mean = sum / static_cast<double>(count);
    const Eigen::Matrix3d cov = sq / static_cast<double>(count) - mean * mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
    if (es.info() != Eigen::Success) return std::size_t{0};
    nn1 = es.eigenvectors().col(0).normalized();
    dd1 = -nn1.dot(mean + ref);
    return count;
  };
  auto support = [&](const Vector3d& nn0, double dd0) {
    std::size_t count = 0;
    for (int i : points) count += std::abs(nn0.dot(at(c, i)) + dd0) < band;
    return count;
  };
  Vector3d nn = best_n;
  double dd = best_d;
  Vector3d refined_n;
  double refined_d = 0;
  const std::size_t before = refine ? refit(best_n, best_d, refined_n, refined_d) : 0;
  // Keep the refinement only when it does not lose support.
  if (before > 0 && support(refined_n, refined_d) >= before) {
    nn = refined_n;
    dd = refined_d;
  }
  if (dd < 0) {  // orient the normal towards the camera (origin on the positive side)
    nn = -nn;
    dd = -dd;
  }
  for (int i : points) {
    if (std::abs(nn.dot(at(c, i)) + dd) < band) {
      out.inlier_mask[i] = 1;
      ++out.inliers;
    }
  }
  out.outliers = n - out.inliers;
  // Shape of the plane: the in-plane extent of its inliers (2D PCA over about a
  // thousand of them), so that a small flat patch is not taken for a table or
  // a door, and its curvature, measured locally per image tile, so that the
  // side of a pot is not either (even with a counter's front edge in line with
  // it). Extent over all inliers, not the largest connected patch: a table 80 %
  // hidden by clutter shows only fragments between the objects.
  if (out.inliers >= 3) {
    Vector3d e1, e2;
    plane_basis(nn, e1, e2);
    out.curvature = plane_curvature(c, points, out.inlier_mask, nn, dd, e1, e2, o);
    const std::size_t stride =
        std::max<std::size_t>(1, out.inliers / static_cast<std::size_t>(std::max<std::int64_t>(1, o.span_points)));
    std::vector<Vector2d> q;
    q.reserve(out.inliers / stride + 1);
    std::size_t k = 0;
    for (int i : points)
      if (out.inlier_mask[i] && (k++ % stride) == 0) q.emplace_back(e1.dot(at(c, i)), e2.dot(at(c, i)));
    const auto [major, minor] = principal_axes_2d(q);
    for (int a = 0; a < 2; ++a) {
      const Vector2d axis = a == 0 ? major : minor;
      double lo = 1e30, hi = -1e30;
      for (const auto& p : q) {
        lo = std::min(lo, axis.dot(p));
        hi = std::max(hi, axis.dot(p));
      }
      out.span[a] = hi - lo;
    }
  }
  out.normal = arr(nn);
  out.d = dd;
  out.found = out.inliers >= min_inliers;
}

PlaneEstimate ransac_plane(const PointCloud& c, const RansacOptions& o, const PlaneConstraint& hint) {
  return ransac_plane(c, c.valid, o, hint);
}

namespace {
// sigma / w of a zero-mean normal whose residuals within +-w have a median
// absolute value of m w (a truncated normal's, 0 <= m < 0.5; the untruncated
// relation is m = 0.6745 sigma / w). Bisection on sigma / w, each step solving
// erf(t / (sigma sqrt 2)) = erf(w / (sigma sqrt 2)) / 2 for t by bisection.
double sigma_of_truncated_mad(double m) {
  auto mad_over_w = [](double s) {  // s = sigma / w
    const double half = 0.5 * std::erf(1.0 / (s * std::numbers::sqrt2));
    double lo = 0.0, hi = 1.0;  // t / w
    for (int k = 0; k < 50; ++k) {
      const double t = 0.5 * (lo + hi);
      (std::erf(t / (s * std::numbers::sqrt2)) < half ? lo : hi) = t;
    }
    return 0.5 * (lo + hi);
  };
  double lo = 1e-4, hi = 10.0;
  for (int k = 0; k < 50; ++k) {
    const double s = std::sqrt(lo * hi);
    (mad_over_w(s) < m ? lo : hi) = s;
  }
  return std::sqrt(lo * hi);
}

bool measures_noise(const PointCloud& c, const RansacOptions& o) {
  return o.noise == "estimate" || (o.noise == "auto" && !c.camera.noise.known());
}
}  // namespace

double residual_scale(const PointCloud& c, const std::vector<int>& points, const Vector3d& n, double d,
                      double window, std::size_t max_points) {
  const std::size_t stride = std::max<std::size_t>(1, points.size() / std::max<std::size_t>(1, max_points));
  std::vector<double> all, dev;
  for (std::size_t k = 0; k < points.size(); k += stride) {
    const double h = n.dot(at(c, points[k])) + d;
    if (std::abs(h) < window) all.push_back(h);
  }
  auto median = [](std::vector<double>& v) {
    const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
    std::nth_element(v.begin(), mid, v.end());
    return *mid;
  };
  if (all.size() < 64) return 0.0;
  const double centre = median(all);  // reorders `all`, which the deviations do not mind
  for (double h : all) dev.push_back(std::abs(h - centre));
  const double mad = median(dev);
  // Within the window the residuals are a truncated normal (plus what lies
  // in it): undo the truncation, which matters once sigma nears the window.
  const double w = window - std::abs(centre);
  if (!(w > 0) || mad >= 0.499 * w) return 10.0 * window;
  return w * sigma_of_truncated_mad(mad / w);
}

double inlier_band(const PointCloud& c, const std::vector<int>& points, const RansacOptions& o) {
  if (o.threshold > 0) return o.threshold;
  const DepthNoise& noise = c.camera.noise;
  if (!noise.known() || points.empty() || o.noise == "estimate") return o.fallback_threshold;
  // The median depth of (up to ~1000 of) the points.
  const std::size_t stride = std::max<std::size_t>(1, points.size() / 1024);
  std::vector<float> z;
  z.reserve(points.size() / stride + 1);
  for (std::size_t k = 0; k < points.size(); k += stride) z.push_back(c.points[points[k]][2]);
  std::nth_element(z.begin(), z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2), z.end());
  return o.threshold_sigmas * noise.at(z[z.size() / 2]);
}

PlaneEstimate ransac_plane(const PointCloud& c, const std::vector<int>& points, const RansacOptions& o,
                           const PlaneConstraint& hint) {
  PlaneEstimate out;
  const double band = inlier_band(c, points, o);
  out.band = band;
  out.inlier_mask.assign(c.points.size(), 0);
  const std::size_t n = points.size();
  const auto min_inliers = static_cast<std::size_t>(std::max<std::int64_t>(0, o.min_inliers));
  if (n < std::max<std::size_t>(3, min_inliers)) {
    out.outliers = n;
    out.enough_points = false;
    return out;
  }
  std::vector<int> pool;
  for (std::size_t i = 0; i < n; i += std::max(1, o.sample_stride)) pool.push_back(points[i]);
  std::mt19937_64 rng(static_cast<std::uint64_t>(o.seed));
  std::uniform_int_distribution<std::size_t> pick(0, pool.size() - 1);
  // Score on a bounded sample: the best hypothesis is as clear on 4k points as
  // on 300k, and the final counts below use every point anyway.
  const int score_stride = static_cast<int>(std::max<std::size_t>(
      {1, static_cast<std::size_t>(std::max(1, o.score_stride)),
       o.max_score_points > 0 ? n / static_cast<std::size_t>(o.max_score_points) : 1}));
  std::size_t best_score = 0;
  Vector3d best_n = Vector3d::UnitZ();
  double best_d = 0;
  // Adaptive: after each better hypothesis with inlier share w, the trials
  // needed to draw one all-inlier sample with probability `confidence` are
  // log(1 - confidence) / log(1 - w^3).
  const std::size_t scored = (n + score_stride - 1) / score_stride;
  int needed = o.iterations;
  const double axis_cos = std::cos(hint.axis_tolerance_deg * std::numbers::pi / 180.0);
  const bool use_up = o.gravity_hypotheses && hint.up.has_value() && !hint.axis;
  const Vector3d up = use_up ? *hint.up : Vector3d::UnitZ();
  for (int it = 0; it < std::min(o.iterations, needed); ++it) {
    const int kind = use_up ? it % 3 : 0;  // 0: three points, 1: horizontal, 2: vertical
    const Vector3d a = at(c, pool[pick(rng)]);
    Vector3d nn;
    if (kind == 1) {
      nn = up;
    } else {
      const Vector3d b = at(c, pool[pick(rng)]);
      nn = kind == 2 ? Vector3d((b - a).cross(up)) : Vector3d((b - a).cross(at(c, pool[pick(rng)]) - a));
    }
    const double len = nn.norm();
    if (len < 1e-9) continue;
    nn /= len;
    if (hint.axis && std::abs(nn.dot(*hint.axis)) < axis_cos) continue;
    const double dd = -nn.dot(a);
    std::size_t score = 0;
    for (std::size_t k = 0; k < n; k += score_stride) {
      const auto& p = c.points[points[k]];
      score += std::abs(nn.x() * p[0] + nn.y() * p[1] + nn.z() * p[2] + dd) < band;
    }
    if (score > best_score) {
      best_score = score;
      best_n = nn;
      best_d = dd;
      const double w = static_cast<double>(score) / static_cast<double>(scored);
      const double miss = 1.0 - w * w * w;
      if (miss <= 1e-12) {
        needed = it + 1;
      } else if (o.confidence < 1.0) {
        needed = static_cast<int>(std::ceil(std::log(1.0 - o.confidence) / std::log(miss)));
      }
    }
  }
  finish_plane(c, points, o, best_n, best_d, out);
  // No noise model: the band from the plane's own residuals (residual_scale).
  // Narrower: refitted (twice: the first refit, over the wide band, is
  // pulled by what lies in it, an object's base). Wider (max_widening > 1: a
  // noisier camera than the fallback assumes, a phone's LiDAR): the same
  // plane, recounted, since a least-squares refit over a wider band would
  // lean on the objects. Not by default: on real depth (the TUM desk, a
  // Kinect at 0.6-0.9 m) the residuals within the first band are nearly flat
  // (papers, cables, the Kinect's depth distortion) and the wider band jumped
  // between 8 and 36 mm from frame to frame.
  if (o.threshold <= 0 && out.found && measures_noise(c, o)) {
    for (int round = 0; round < 2 && out.found; ++round) {
      const Vector3d fn(out.normal[0], out.normal[1], out.normal[2]);
      const double sigma = residual_scale(c, points, fn, out.d, out.band);
      if (!(sigma > 0)) break;
      // (a min_threshold above the first band wins: std::clamp needs lo <= hi)
      const double widest = std::max(o.min_threshold, std::max(1.0, o.max_widening) * band);
      const double measured = std::clamp(o.threshold_sigmas * sigma, o.min_threshold, widest);
      if (std::abs(measured - out.band) < 0.05 * out.band) break;
      const bool narrower = measured < out.band;
      out.band = measured;
      finish_plane(c, points, o, fn, out.d, out, narrower);
      if (!narrower) break;
    }
  }
  return out;
}

std::optional<PlanePose> robust_plane_pose(const PointCloud& c, const PlaneEstimate& plane, std::size_t max_points,
                                           int iterations) {
  if (!plane.found || plane.band <= 0 || plane.inlier_mask.size() != c.points.size()) return std::nullopt;
  // Every step-th valid point, those of them that are inliers: about
  // max_points of the inliers, spread as the valid points are.
  const std::size_t inliers = static_cast<std::size_t>(std::max<std::int64_t>(plane.inliers, 1));
  const std::size_t step = std::max<std::size_t>(1, inliers / std::max<std::size_t>(max_points, 1));
  // Relative to a point on the plane (well-conditioned moments), as floats
  // of the cloud's own precision.
  std::vector<std::array<double, 3>> pts;
  pts.reserve(std::min(inliers, max_points + 1));
  Vector3d ref = Vector3d::Zero();
  for (std::size_t k = 0; k < c.valid.size(); k += step)
    if (const int i = c.valid[k]; plane.inlier_mask[static_cast<std::size_t>(i)]) {
      if (pts.empty()) ref = at(c, i);
      const Vector3d q = at(c, i) - ref;
      pts.push_back({q.x(), q.y(), q.z()});
    }
  if (pts.size() < 3) return std::nullopt;
  Vector3d n(plane.normal[0], plane.normal[1], plane.normal[2]);
  double d = plane.d;
  const double inv_band = 1.0 / plane.band;
  for (int it = 0; it < iterations; ++it) {
    // The weighted moments, the six distinct second ones, in scalars.
    const double dr = (n.dot(ref) + d) * inv_band, nx = n.x() * inv_band, ny = n.y() * inv_band,
                 nz = n.z() * inv_band;
    double ws = 0, sx = 0, sy = 0, sz = 0, sxx = 0, sxy = 0, sxz = 0, syy = 0, syz = 0, szz = 0;
    for (const auto& q : pts) {
      const double u = nx * q[0] + ny * q[1] + nz * q[2] + dr;
      if (u >= 1 || u <= -1) continue;
      const double a = 1 - u * u, w = a * a;
      const double wx = w * q[0], wy = w * q[1], wz = w * q[2];
      ws += w;
      sx += wx, sy += wy, sz += wz;
      sxx += wx * q[0], sxy += wx * q[1], sxz += wx * q[2];
      syy += wy * q[1], syz += wy * q[2], szz += wz * q[2];
    }
    if (!(ws > 0)) return std::nullopt;
    const Vector3d mean(sx / ws, sy / ws, sz / ws);
    Eigen::Matrix3d s2;
    s2 << sxx, sxy, sxz, sxy, syy, syz, sxz, syz, szz;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(s2 / ws - mean * mean.transpose());
    if (es.info() != Eigen::Success) return std::nullopt;
    Vector3d m = es.eigenvectors().col(0).normalized();
    if (m.dot(n) < 0) m = -m;  // the estimate's orientation
    n = m;
    d = -n.dot(mean + ref);
  }
  return PlanePose{arr(n), d};
}

namespace {
// A plane found over a subset of the points, counted over the whole view
// (inliers and outliers of every valid point, refitted over them).
PlaneEstimate over_view(const PointCloud& c, const PlaneEstimate& sub, const RansacOptions& o) {
  PlaneEstimate full;
  full.band = sub.band;
  finish_plane(c, c.valid, o, Vector3d(sub.normal[0], sub.normal[1], sub.normal[2]), sub.d, full);
  return full;
}
}  // namespace

PlaneEstimate aimed_plane(const PointCloud& c, PlaneEstimate found, const RansacOptions& o, const AimOptions& aim) {
  if (!found.found || aim.aim_deg <= 0) return found;
  const Vector3d n(found.normal[0], found.normal[1], found.normal[2]);
  const double t = std::tan(aim.aim_deg * std::numbers::pi / 180.0);
  const double t2 = t * t;
  // The points where the hand is heading: within aim_deg of the optical axis.
  std::size_t on_found = 0;
  std::vector<int> front;  // ... off the plane, on the camera's side of it
  for (int i : c.valid) {
    const auto& p = c.points[i];
    if (static_cast<double>(p[0]) * p[0] + static_cast<double>(p[1]) * p[1] > t2 * p[2] * p[2]) continue;
    if (found.inlier_mask[i]) {
      ++on_found;
    } else if (n.dot(at(c, i)) + found.d >= found.band) {
      front.push_back(i);
    }
  }
  if (front.size() <= on_found || front.size() < 3) return found;
  // A plane parallel to the found one among them, holding more of the aim
  // than the found plane does.
  RansacOptions fo = o;
  fo.min_inliers = std::max<std::int64_t>(static_cast<std::int64_t>(on_found) + 1, 3);
  PlaneConstraint parallel;
  parallel.axis = n;
  parallel.axis_tolerance_deg = aim.parallel_tolerance_deg;
  const PlaneEstimate near = ransac_plane(c, front, fo, parallel);
  if (!near.found) return found;
  // Verified over the whole view: wide enough to be a support, and enough of it.
  PlaneEstimate full = over_view(c, near, o);
  if (!full.found || full.span[1] < aim.min_span) return found;
  // The refits take the normal from the data: still parallel?
  const Vector3d fn(full.normal[0], full.normal[1], full.normal[2]);
  if (std::abs(fn.dot(n)) < std::cos(aim.parallel_tolerance_deg * std::numbers::pi / 180.0)) return found;
  // How far in front of the found plane, at the nearer plane's inliers.
  Vector3d mean = Vector3d::Zero();
  std::size_t k = 0;
  for (int i : c.valid)
    if (full.inlier_mask[i]) mean += at(c, i), ++k;
  if (k == 0 || n.dot(mean / static_cast<double>(k)) + found.d < aim.min_separation) return found;
  full.aimed = true;
  return full;
}

PlaneEstimate below_ceiling(const PointCloud& c, PlaneEstimate found, const RansacOptions& o, const Vector3d& up,
                            double tolerance_deg, const PlaneConstraint& constraint) {
  if (!found.found || !(up.norm() > 0)) return found;
  Vector3d n(found.normal[0], found.normal[1], found.normal[2]);
  if (found.d < 0) n = -n;  // the camera's side
  if (n.dot(up.normalized()) > -std::cos(tolerance_deg * std::numbers::pi / 180.0)) return found;
  std::vector<int> rest;
  rest.reserve(c.valid.size());
  for (int i : c.valid)
    if (!found.inlier_mask[static_cast<std::size_t>(i)]) rest.push_back(i);
  const PlaneEstimate next = ransac_plane(c, rest, o, constraint);
  if (!next.found) return found;
  PlaneEstimate full = over_view(c, next, o);
  return full.found ? full : found;
}

void classify_orientation(PlaneEstimate& plane, const Gravity& g, double tol) {
  if (!plane.found || !g.known) {
    plane.orientation = plane.found ? Orientation::kUnknown : Orientation::kNone;
    plane.angle_to_gravity_deg = -1;
    return;
  }
  const Vector3d n(plane.normal[0], plane.normal[1], plane.normal[2]);
  const Vector3d up = -Vector3d(g.down[0], g.down[1], g.down[2]).normalized();
  const double angle = std::acos(std::clamp(std::abs(n.dot(up)), 0.0, 1.0)) * 180.0 / std::numbers::pi;
  plane.angle_to_gravity_deg = angle;
  plane.orientation = angle <= tol ? Orientation::kHorizontal
                                   : (angle >= 90.0 - tol ? Orientation::kVertical : Orientation::kOblique);
}

void RansacOptions::visit(ParamVisitor& v) {
  v.field("threshold", threshold,
          "inlier distance to the plane (m); 0 = threshold_sigmas x the camera's depth noise at the "
          "points' median depth (fallback_threshold when the camera gives no noise model)",
          Limits::range(0.0, 0.5));
  v.field("threshold_sigmas", threshold_sigmas,
          "threshold 0: the band in standard deviations of the depth noise (2.5: 98.8 % of a flat "
          "surface's points under Gaussian noise)",
          Limits::range(0.5, 10));
  v.field("fallback_threshold", fallback_threshold,
          "threshold 0 and no noise model: this (m; the paper's sensor at 30-60 cm); when the "
          "noise is measured, the first pass's band", Limits::range(1e-4, 0.5));
  v.field("noise", noise,
          "threshold 0: the depth noise from the camera's model, else fallback_threshold (model); "
          "from the model, else measured (auto); measured even with a model (estimate). "
          "Measured: threshold_sigmas x the plane's own residual scale (1.4826 x median absolute "
          "deviation, corrected for the truncation at the band) after a first pass with "
          "fallback_threshold (see max_widening)",
          Limits::one_of({"auto", "model", "estimate"}));
  v.field("min_threshold", min_threshold, "... the measured band is at least this (m)",
          Limits::range(1e-4, 0.5));
  v.field("max_widening", max_widening,
          "... and at most this many first-pass bands (1: it only narrows; a wider one recounts "
          "the plane without a refit; up to 3: beyond, the residuals are nearly uniform within "
          "the first band and say little)",
          Limits::range(1.0, 3.0));
  v.field("iterations", iterations, "at most this many hypotheses", Limits::range(1, 100000));
  v.field("confidence", confidence, "adaptive stop: probability of having drawn an all-inlier sample",
          Limits::range(0.0, 1.0));
  v.field("sample_stride", sample_stride, "hypotheses from every n-th valid point", Limits::range(1, 64));
  v.field("score_stride", score_stride, "score on every n-th valid point", Limits::range(1, 64));
  v.field("max_score_points", max_score_points,
          "... and on at most about this many (the best hypothesis is as clear on 4k points as on "
          "300k; the final counts use every point; 0 = no cap)",
          Limits::at_least(0));
  v.field("min_inliers", min_inliers, "fewer inliers: no plane", Limits::at_least(3));
  v.field("seed", seed, "random seed (mixed with the frame number: reproducible per frame)");
  v.field("gravity_hypotheses", gravity_hypotheses,
          "with gravity known, a third of the hypotheses horizontal (1 point) and a third vertical "
          "(2 points); off by default (measured: occlusion 80 % 96.7 -> 100 % tabletop, but the pot "
          "approach 96.7 -> 91.7 %: the counter wins more often)");
  v.field("span_points", span_points, "the plane's in-plane extent from about this many inliers",
          Limits::at_least(16));
  v.field("curvature_tiles_u", curvature_tiles_u,
          "curvature: image tiles across (one quadric per tile, median weighted by inliers)",
          Limits::range(1, 64));
  v.field("curvature_tiles_v", curvature_tiles_v, "curvature: image tiles down", Limits::range(1, 64));
  v.field("curvature_tile_points", curvature_tile_points,
          "curvature: each tile's quadric from about this many of its inliers", Limits::at_least(6));
  v.field("curvature_min_points", curvature_min_points,
          "curvature: tiles with fewer inliers are not measured", Limits::at_least(6));
}

}  // namespace graspflow::perception
