#include "geometry.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <optional>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

namespace graspflow::perception {

using Eigen::Vector2d;
using Eigen::Vector3d;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
// A curvature tile whose inliers span less than this across (relative to
// along) is a strip: a strip says nothing about the bend across it.
constexpr double kMinTileAspect = 0.25;
// Height histograms with more bins than this come from a wild outlier.
constexpr std::size_t kMaxLevelBins = 100000;

Vector3d at(const PointCloud& c, int i) {
  const auto& p = c.points[i];
  return {p[0], p[1], p[2]};
}

Vec3 arr(const Vector3d& v) { return {v.x(), v.y(), v.z()}; }

// Principal axes of 2D points: (major, minor), unit.
std::pair<Vector2d, Vector2d> principal_axes_2d(const std::vector<Vector2d>& q) {
  Vector2d mean = Vector2d::Zero();
  for (const auto& p : q) mean += p;
  mean /= static_cast<double>(q.size());
  Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
  for (const auto& p : q) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(cov);
  return {es.eigenvectors().col(1), es.eigenvectors().col(0)};
}

// The q-quantile of v (reorders v).
double quantile(std::vector<double>& v, double q) {
  auto it = v.begin() + static_cast<std::ptrdiff_t>(q * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), it, v.end());
  return *it;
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

namespace {

// Largest principal curvature (1/m) of points on a plane: the residuals
// h = n.p + d fitted by a quadric h = a u^2 + b uv + c v^2 + e u + f v + g over
// the in-plane coordinates. Flat gives ~0 whatever the noise; the band of a
// cylinder of radius r inside the threshold gives ~1/r. nullopt when the
// points do not span two dimensions.
std::optional<double> quadric_curvature(const std::vector<Vector3d>& pts, const Vector3d& n,
                                        double d, const Vector3d& e1, const Vector3d& e2) {
  using Vector6d = Eigen::Matrix<double, 6, 1>;
  if (pts.size() < 12) return std::nullopt;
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
  std::vector<std::vector<int>> tiles(static_cast<std::size_t>(kCols * kRows));
  const bool organized = c.width > 0 && c.height > 0;  // else one tile
  for (int i : points) {
    if (!mask[i]) continue;
    if (!organized) {
      tiles[0].push_back(i);
      continue;
    }
    const int u = i % c.width, v = i / c.width;
    tiles[static_cast<std::size_t>((v * kRows / c.height) * kCols + u * kCols / c.width)].push_back(i);
  }

  std::vector<std::pair<double, std::size_t>> found;  // curvature, weight
  std::vector<Vector3d> pts;
  for (const auto& tile : tiles) {
    if (static_cast<std::int64_t>(tile.size()) < o.curvature_min_points) continue;
    const std::size_t stride =
        std::max<std::size_t>(1, tile.size() / static_cast<std::size_t>(std::max<std::int64_t>(1, o.curvature_tile_points)));
    pts.clear();
    for (std::size_t k = 0; k < tile.size(); k += stride) pts.push_back(at(c, tile[k]));
    if (auto k = quadric_curvature(pts, n, d, e1, e2)) found.emplace_back(std::abs(*k), tile.size());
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

PlaneEstimate ransac_plane(const PointCloud& c, const RansacOptions& o, const PlaneConstraint& hint) {
  return ransac_plane(c, c.valid, o, hint);
}

PlaneEstimate ransac_plane(const PointCloud& c, const std::vector<int>& points, const RansacOptions& o,
                           const PlaneConstraint& hint) {
  PlaneEstimate out;
  out.inlier_mask.assign(c.points.size(), 0);
  const std::size_t n = points.size();
  const auto min_inliers = static_cast<std::size_t>(std::max<std::int64_t>(0, o.min_inliers));
  if (n < std::max<std::size_t>(3, min_inliers)) {
    out.outliers = n;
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
  const std::optional<Vector3d> up = o.gravity_hypotheses ? hint.up : std::nullopt;
  for (int it = 0; it < std::min(o.iterations, needed); ++it) {
    const int kind = up && !hint.axis ? it % 3 : 0;  // 0: three points, 1: horizontal, 2: vertical
    const Vector3d a = at(c, pool[pick(rng)]);
    Vector3d nn;
    if (kind == 1) {
      nn = *up;
    } else {
      const Vector3d b = at(c, pool[pick(rng)]);
      nn = kind == 2 ? Vector3d((b - a).cross(*up)) : Vector3d((b - a).cross(at(c, pool[pick(rng)]) - a));
    }
    const double len = nn.norm();
    if (len < 1e-9) continue;
    nn /= len;
    if (hint.axis && std::abs(nn.dot(*hint.axis)) < axis_cos) continue;
    const double dd = -nn.dot(a);
    std::size_t score = 0;
    for (std::size_t k = 0; k < n; k += score_stride) {
      const auto& p = c.points[points[k]];
      score += std::abs(nn.x() * p[0] + nn.y() * p[1] + nn.z() * p[2] + dd) < o.threshold;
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
  // Refine by least squares on all inliers (moments accumulated in one pass,
  // about a reference point to keep the sums well conditioned), then recount.
  auto refit = [&](const Vector3d& nn0, double dd0, Vector3d& nn1, double& dd1) {
    Vector3d ref = Vector3d::Zero(), sum = Vector3d::Zero();
    Eigen::Matrix3d sq = Eigen::Matrix3d::Zero();
    std::size_t count = 0;
    for (int i : points) {
      const Vector3d p = at(c, i);
      if (std::abs(nn0.dot(p) + dd0) >= o.threshold) continue;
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
    for (int i : points) count += std::abs(nn0.dot(at(c, i)) + dd0) < o.threshold;
    return count;
  };
  Vector3d nn = best_n;
  double dd = best_d;
  Vector3d refined_n;
  double refined_d = 0;
  const std::size_t before = refit(best_n, best_d, refined_n, refined_d);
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
    if (std::abs(nn.dot(at(c, i)) + dd) < o.threshold) {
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
  return out;
}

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

void classify_orientation(PlaneEstimate& plane, const Gravity& g, double tol) {
  if (!plane.found || !g.known) {
    plane.orientation = plane.found ? "unknown" : "none";
    plane.angle_to_gravity_deg = -1;
    return;
  }
  const Vector3d n(plane.normal[0], plane.normal[1], plane.normal[2]);
  const Vector3d up = -Vector3d(g.down[0], g.down[1], g.down[2]).normalized();
  const double angle = std::acos(std::clamp(std::abs(n.dot(up)), 0.0, 1.0)) * 180.0 / std::numbers::pi;
  plane.angle_to_gravity_deg = angle;
  plane.orientation = angle <= tol ? "horizontal" : (angle >= 90.0 - tol ? "vertical" : "oblique");
}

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

std::vector<Vector2d> convex_hull(std::vector<Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const Vector2d& a, const Vector2d& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (p.size() < 3) return p;
  auto cross = [](const Vector2d& o, const Vector2d& a, const Vector2d& b) {
    return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
  };
  std::vector<Vector2d> h(2 * p.size());
  std::size_t k = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 0) --k;
    h[k++] = p[i];
  }
  for (std::size_t i = p.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && cross(h[k - 2], h[k - 1], p[i - 1]) <= 0) --k;
    h[k++] = p[i - 1];
  }
  h.resize(k - 1);
  return h;
}

bool inside_convex(const std::vector<Vector2d>& h, const Vector2d& p) {
  if (h.size() < 3) return false;
  for (std::size_t i = 0; i < h.size(); ++i) {
    const Vector2d& a = h[i];
    const Vector2d& b = h[(i + 1) % h.size()];
    if ((b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x()) < 0) return false;
  }
  return true;
}

void plane_basis(const Vector3d& n, Vector3d& e1, Vector3d& e2) {
  const Vector3d ref = std::abs(n.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
  e1 = n.cross(ref).normalized();
  e2 = n.cross(e1);
}

DetectedObject object_on_plane(const PointCloud& c, const std::vector<int>& pixels,
                               const Vector3d& n, double d, double top_q, double isotropy,
                               bool outer, std::optional<double> top_level) {
  Vector3d e1, e2;
  plane_basis(n, e1, e2);
  std::vector<Vector2d> uv;
  std::vector<double> heights;
  uv.reserve(pixels.size());
  heights.reserve(pixels.size());
  for (int i : pixels) {
    const Vector3d p = at(c, i);
    uv.emplace_back(e1.dot(p), e2.dot(p));
    heights.push_back(n.dot(p) + d);
  }
  const auto [a_major, a_minor] = principal_axes_2d(uv);
  // Extents from the 1st and 99th percentiles: robust to flying pixels at the rim.
  std::vector<double> s1, s2;
  s1.reserve(uv.size());
  s2.reserve(uv.size());
  for (const auto& q : uv) {
    s1.push_back(a_major.dot(q));
    s2.push_back(a_minor.dot(q));
  }
  const double lo1 = quantile(s1, 0.01), hi1 = quantile(s1, 0.99);
  const double lo2 = quantile(s2, 0.01), hi2 = quantile(s2, 0.99);
  // The top: a flat top face's fitted level when there is one (unbiased), else
  // a high quantile of the heights (biased up by ~1.6 noise std at 0.95).
  const double top = std::max(top_level ? *top_level : quantile(heights, top_q), 1e-3);
  const Vector2d centre2 = a_major * (lo1 + hi1) / 2 + a_minor * (lo2 + hi2) / 2;
  const double len_major = hi1 - lo1, len_minor = hi2 - lo2;
  // Standing on the plane: the centre is half its height up. Protruding (a knob
  // on a stem): the graspable part is the outer end, about as deep as it is wide.
  const double up = outer ? std::max(top / 2, top - len_minor / 2) : top / 2;
  const Vector3d on_plane = e1 * centre2.x() + e2 * centre2.y() - n * d;
  const Vector3d centre = on_plane + n * up;
  const Vector3d major = (e1 * a_major.x() + e2 * a_major.y()).normalized();
  Vector3d minor = (e1 * a_minor.x() + e2 * a_minor.y()).normalized();
  double grasp_width = len_minor;
  if (len_major > 0 && len_minor / len_major > isotropy) {
    // Round: every in-plane axis is a minor axis; grasp across the view
    // (perpendicular to the plane normal and the optical axis).
    const Vector3d across = n.cross(Vector3d::UnitZ());
    if (across.norm() > 1e-6) {
      minor = across.normalized();
      grasp_width = 0.5 * (len_major + len_minor);
    }
  }
  DetectedObject o;
  o.points = pixels.size();
  o.pixels = pixels;
  o.centroid = arr(centre);
  // Axes sorted by extent: major, middle, minor (the height may be any of them).
  std::array<std::pair<double, Vector3d>, 3> ax = {
      std::pair{len_major, major}, std::pair{len_minor, minor}, std::pair{top, Vector3d(n)}};
  std::sort(ax.begin(), ax.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  for (int k = 0; k < 3; ++k) {
    o.axes[k] = arr(ax[k].second);
    o.extent[k] = ax[k].first;
  }
  // Grasp: the two side centres along the minor axis parallel to the plane.
  o.grasp = {arr(centre - minor * (grasp_width / 2)), arr(centre + minor * (grasp_width / 2))};
  return o;
}

namespace {

// Fills a box's axes, extent, centre and grasp points: the minor axis taken
// perpendicular to "up" (of the two axes most horizontal, the shorter one).
void set_box(DetectedObject& o, const Vector3d& centre, const Eigen::Matrix3d& axes, const Vector3d& extent,
             const Vector3d& up) {
  o.centroid = arr(centre);
  for (int k = 0; k < 3; ++k) {
    o.axes[k] = arr(axes.col(k));
    o.extent[k] = extent[k];
  }
  std::array<int, 3> order = {0, 1, 2};
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return std::abs(axes.col(a).dot(up)) < std::abs(axes.col(b).dot(up));
  });
  const int minor = extent[order[0]] <= extent[order[1]] ? order[0] : order[1];
  Vector3d dir = axes.col(minor) - up * axes.col(minor).dot(up);
  if (dir.norm() < 1e-6) dir = axes.col(minor);
  dir.normalize();
  const double half = extent[minor] / 2;
  o.grasp = {arr(centre - dir * half), arr(centre + dir * half)};
}

}  // namespace

void stretch_major(DetectedObject& o, double lo, double hi, const Vector3d& up) {
  Eigen::Matrix3d axes;
  for (int k = 0; k < 3; ++k) axes.col(k) = Vector3d(o.axes[k][0], o.axes[k][1], o.axes[k][2]);
  const Vector3d centre = Vector3d(o.centroid[0], o.centroid[1], o.centroid[2]) + axes.col(0) * ((lo + hi) / 2);
  set_box(o, centre, axes, Vector3d(hi - lo, o.extent[1], o.extent[2]), up);
}

DetectedObject object_by_pca(const PointCloud& c, const std::vector<int>& pixels, const Vector3d& up,
                             bool hidden_depth) {
  Vector3d mean = Vector3d::Zero();
  for (int i : pixels) mean += at(c, i);
  mean /= static_cast<double>(pixels.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (int i : pixels) cov += (at(c, i) - mean) * (at(c, i) - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  DetectedObject o;
  o.points = pixels.size();
  o.pixels = pixels;
  Eigen::Matrix3d axes;
  for (int k = 0; k < 3; ++k) axes.col(k) = es.eigenvectors().col(2 - k);  // major first
  if (hidden_depth) {
    // Only the front of a bar is seen: its cross-section is taken across the
    // view (s) and along it (v), both perpendicular to the major axis.
    const Vector3d major = axes.col(0);
    Vector3d v = mean.normalized() - major * mean.normalized().dot(major);
    if (v.norm() > 1e-6) {
      v.normalize();
      axes.col(1) = major.cross(v).normalized();
      axes.col(2) = v;
    }
  }
  Vector3d lo = Vector3d::Constant(1e30), hi = Vector3d::Constant(-1e30);
  for (int i : pixels) {
    const Vector3d q = axes.transpose() * (at(c, i) - mean);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  if (hidden_depth && hi[2] - lo[2] < hi[1] - lo[1]) {
    // The unseen back: as deep as the bar is thick across the view.
    hi[2] = lo[2] + (hi[1] - lo[1]);
  }
  const Vector3d extent = hi - lo;
  set_box(o, mean + axes * ((lo + hi) / 2), axes, extent, up);
  return o;
}

int target_nearest_axis(const std::vector<DetectedObject>& objects) {
  int best = -1;
  double best_angle = 1e30;
  for (std::size_t k = 0; k < objects.size(); ++k) {
    const auto& c = objects[k].centroid;
    const double norm = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
    if (norm <= 0) continue;
    const double angle = std::acos(std::clamp(c[2] / norm, -1.0, 1.0));
    if (angle < best_angle) {
      best_angle = angle;
      best = static_cast<int>(k);
    }
  }
  return best;
}

namespace {

// The flat top face of a cluster on the plane (n, d): a RANSAC plane within 10
// degrees of the plane's orientation, its level (height above the plane, at
// its inliers' centre of mass), and whether it holds top_face_share of them.
struct TopFace {
  PlaneEstimate plane;
  double level = 0.0;
  bool share_ok = false;
};
TopFace top_face(const PointCloud& c, const std::vector<int>& comp, const Vector3d& n, double d,
                 const PlaneObjectsOptions& o) {
  TopFace f;
  if (static_cast<std::int64_t>(comp.size()) < 2 * o.min_points) return f;
  RansacOptions ro;
  ro.threshold = o.stack_threshold;
  ro.min_inliers = o.min_points;
  ro.seed = static_cast<std::int64_t>(comp.size());  // deterministic per cluster
  PlaneConstraint parallel;
  parallel.axis = n;
  parallel.axis_tolerance_deg = o.top_face_tolerance_deg;
  f.plane = ransac_plane(c, comp, ro, parallel);
  if (!f.plane.found) return f;
  Vector3d mean = Vector3d::Zero();
  std::size_t k = 0;
  for (int i : comp)
    if (f.plane.inlier_mask[i]) mean += at(c, i), ++k;
  mean /= static_cast<double>(std::max<std::size_t>(k, 1));
  f.level = n.dot(mean) + d;
  f.share_ok = static_cast<double>(f.plane.inliers) >= o.top_face_share * static_cast<double>(comp.size());
  return f;
}

}  // namespace

Objects objects_on_plane(const PointCloud& c, const PlaneEstimate& plane, const PlaneObjectsOptions& o) {
  Objects out;
  if (!plane.found) return out;
  const Vector3d n(plane.normal[0], plane.normal[1], plane.normal[2]);
  Vector3d e1, e2;
  plane_basis(n, e1, e2);
  // Convex hull of the plane's inliers, in plane coordinates.
  // The hull needs few points: every hull_stride-th inlier, at most ~hull_points.
  const std::size_t hull_stride =
      std::max<std::size_t>(static_cast<std::size_t>(std::max(1, o.hull_stride)),
                            plane.inliers / static_cast<std::size_t>(std::max<std::int64_t>(1, o.hull_points)));
  std::vector<Vector2d> in2;
  std::size_t seen = 0;
  for (int i : c.valid) {
    if (!plane.inlier_mask[i]) continue;
    if (seen++ % hull_stride != 0) continue;
    const Vector3d p = at(c, i);
    in2.emplace_back(e1.dot(p), e2.dot(p));
  }
  const std::vector<Vector2d> hull = convex_hull(std::move(in2));
  // The prism: above the plane, below max_height, inside the hull.
  std::vector<std::uint8_t> mask(c.points.size(), 0);
  for (int i : c.valid) {
    if (plane.inlier_mask[i]) continue;
    const Vector3d p = at(c, i);
    const double h = n.dot(p) + plane.d;
    if (h < o.min_height || h > o.max_height) continue;
    if (!inside_convex(hull, {e1.dot(p), e2.dot(p)})) continue;
    mask[i] = 1;
  }
  // The border is that of the depth data's field of view: the bounding box of
  // the valid pixels (registered Kinect-class frames have empty margins).
  int u0 = c.width, u1 = -1, v0 = c.height, v1 = -1;
  if (o.border_margin > 0) {
    for (int i : c.valid) {
      const int u = i % c.width, v = i / c.width;
      u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
    }
  }
  auto cut = [&](const std::vector<int>& comp) {
    const int m = o.border_margin;
    for (int i : comp) {
      const int u = i % c.width, v = i / c.width;
      if (u < u0 + m || v < v0 + m || u > u1 - m || v > v1 - m) return true;
    }
    return false;
  };
  // Stacked planes (the paper: a book on a table is a plane of its own from
  // 1.9 cm up): a cluster whose top is a wide horizontal plane at least
  // stack_min_height above is a support; what stands on it are the objects.
  struct Found {
    std::vector<int> pixels;
    Vector3d n;
    double d;
    std::optional<double> top;  ///< level of a flat top face above the plane
  };
  std::vector<Found> found;
  for (auto& comp : grid_components(c, mask, o.max_gap, static_cast<std::size_t>(o.min_points))) {
    TopFace face = top_face(c, comp, n, plane.d, o);
    if (face.plane.found && o.stack_min_height > 0 && face.plane.span[1] >= o.stack_min_span &&
        face.level >= o.stack_min_height) {
      const PlaneEstimate& top = face.plane;
      const Vector3d tn(top.normal[0], top.normal[1], top.normal[2]);
      std::vector<std::uint8_t> on(c.points.size(), 0);
      for (int i : comp) {
        const double h = tn.dot(at(c, i)) + top.d;
        on[i] = !top.inlier_mask[i] && h >= o.min_height && h <= o.max_height;
      }
      auto parts = grid_components(c, on, o.max_gap, static_cast<std::size_t>(o.min_points), &comp);
      if (!parts.empty()) {
        for (auto& part : parts) {
          const TopFace pf = top_face(c, part, tn, top.d, o);
          found.push_back({std::move(part), tn, top.d, pf.share_ok ? std::optional(pf.level) : std::nullopt});
        }
        continue;
      }
    }
    const std::optional<double> top_level = face.share_ok ? std::optional(face.level) : std::nullopt;
    found.push_back({std::move(comp), n, plane.d, top_level});
  }
  for (const auto& [comp, fn, fd, ftop] : found) {
    if (o.border_margin > 0 && cut(comp)) continue;
    DetectedObject obj = object_on_plane(c, comp, fn, fd, o.top_quantile, o.isotropy, o.outer, ftop);
    if (o.max_extent > 0 && obj.extent[0] > o.max_extent) continue;
    if (o.max_distance > 0 && Vector3d(obj.centroid[0], obj.centroid[1], obj.centroid[2]).norm() > o.max_distance)
      continue;
    out.objects.push_back(std::move(obj));
  }
  out.target = target_nearest_axis(out.objects);
  return out;
}

}  // namespace graspflow::perception

// ---------------------------------------------------------------- parameters
// The options structs are the nodes' parameter structs: each field named,
// documented and range-checked once, here.

namespace graspflow::perception {

void CloudOptions::visit(ParamVisitor& v) {
  v.field("min_range", min_range, "drop points nearer than this (m)", Limits::at_least(0));
  v.field("max_range", max_range, "drop points farther than this (m)", Limits::at_least(0));
  v.field("stride", stride, "keep every n-th pixel in u and v (decimation)", Limits::range(1, 16));
}

void RansacOptions::visit(ParamVisitor& v) {
  v.field("threshold", threshold, "inlier distance to the plane (m)", Limits::range(1e-4, 0.5));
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

void PlaneObjectsOptions::visit(ParamVisitor& v) {
  v.field("min_height", min_height, "points nearer the plane are plane noise (m)", Limits::at_least(0));
  v.field("max_height", max_height, "ignore points farther above the plane (m)", Limits::at_least(0));
  v.field("max_gap", max_gap, "grid neighbours farther apart belong to different objects (m)",
          Limits::at_least(1e-4));
  v.field("min_points", min_points, "smaller clusters are dropped", Limits::at_least(1));
  v.field("top_quantile", top_quantile,
          "height quantile taken as the object's top when it has no flat top face",
          Limits::range(0.5, 1.0));
  v.field("hull_stride", hull_stride, "the plane's hull from every n-th inlier", Limits::range(1, 1000));
  v.field("hull_points", hull_points, "... and from at most about this many", Limits::at_least(16));
  v.field("isotropy", isotropy, "footprint minor/major above this: round, grasped across the view",
          Limits::range(0.0, 1.0));
  v.field("outer", outer, "grasp the outer end of protruding objects (knobs), not their middle");
  v.field("stack_min_height", stack_min_height,
          "a cluster topped by a horizontal plane this far above is a support (book, tray) for "
          "what stands on it (m; 0 = off; the paper: 1.9 cm)",
          Limits::at_least(0));
  v.field("stack_min_span", stack_min_span, "... when that plane's inliers span this in-plane (m)",
          Limits::at_least(0));
  v.field("stack_threshold", stack_threshold, "inlier distance of a cluster's top-face plane (m)",
          Limits::range(1e-4, 0.1));
  v.field("top_face_tolerance_deg", top_face_tolerance_deg,
          "a top face is within this angle of parallel to the plane", Limits::range(0, 45));
  v.field("top_face_share", top_face_share,
          "the top face gives the object's top when it holds this share of its points",
          Limits::range(0.0, 1.0));
  v.field("max_extent", max_extent,
          "drop objects whose footprint is longer than this: not hand-sized (m; 0 = keep)",
          Limits::at_least(0));
  v.field("max_distance", max_distance,
          "drop objects farther from the camera than this: out of reach (m; 0 = keep)",
          Limits::at_least(0));
  v.field("border_margin", border_margin,
          "drop objects with a pixel this close to the border of the valid depth: cut, box "
          "unreliable (px; 0 = keep)",
          Limits::at_least(0));
}

}  // namespace graspflow::perception
