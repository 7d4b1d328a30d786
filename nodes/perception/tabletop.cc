#include "perception/tabletop.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>

#include "perception/boxes.h"
#include "perception/detail.h"
#include "perception/grid.h"
#include "perception/handle.h"
#include "perception/hull.h"

namespace graspflow::perception {

using Eigen::Vector2d;
using Eigen::Vector3d;
using detail::arr;
using detail::at;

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

// Visible area of a set of pixels (m^2): each point's pixel footprint
// z^2 / (fx fy), facing the camera. Without intrinsics (an unorganized
// cloud) there is no footprint: +infinity, so that area limits pass.
double visible_area(const PointCloud& c, const std::vector<int>& pixels) {
  if (!(c.camera.fx > 0 && c.camera.fy > 0)) return std::numeric_limits<double>::infinity();
  double sum = 0;
  for (int i : pixels) sum += static_cast<double>(c.points[i][2]) * c.points[i][2];
  return sum / (c.camera.fx * c.camera.fy);
}

// How much of a face is surface rather than hole: occupied / (occupied +
// enclosed empty), on square cells in the face's plane twice the typical pixel
// footprint there (z / (f cos), cos between the viewing ray and the face's
// normal, at least kMinFootprintCos). A cell of a surface holds several
// pixels, so noise that pushes some out of the face's inlier band leaves it
// occupied. Empty cells reachable from outside are not holes: coplanar
// supports side by side (a tray beside a board) stay surfaces; the inside of
// a ring (the rim of a mug or a bowl) is a hole. An object standing on a
// support hides its footprint and a shadow behind it: a hole much smaller
// than the support.
constexpr double kMinFootprintCos = 0.2;
constexpr double kMaxCoverageCells = 250000;
double face_coverage(const PointCloud& c, const std::vector<int>& comp, const PlaneEstimate& face) {
  if (!(c.camera.fx > 0 && c.camera.fy > 0)) return 1.0;
  const Vector3d n(face.normal[0], face.normal[1], face.normal[2]);
  Vector3d e1, e2;
  plane_basis(n, e1, e2);
  const double f = std::sqrt(c.camera.fx * c.camera.fy);
  std::vector<Vector2d> q;
  std::vector<double> side;
  Eigen::AlignedBox2d box;
  for (int i : comp) {
    if (!face.inlier_mask[i]) continue;
    const Vector3d p = at(c, i);
    q.emplace_back(e1.dot(p), e2.dot(p));
    box.extend(q.back());
    const double cos = std::max(kMinFootprintCos, std::abs(n.dot(p)) / std::max(1e-9, p.norm()));
    side.push_back(std::abs(p.z()) / (f * cos));
  }
  if (q.size() < 3) return 0.0;
  std::nth_element(side.begin(), side.begin() + static_cast<std::ptrdiff_t>(side.size() / 2), side.end());
  const double cell = std::max(2.0 * side[side.size() / 2],
                               std::sqrt(box.sizes().prod() / kMaxCoverageCells));
  // One empty cell of margin all round, so that "outside" is connected.
  const int cols = static_cast<int>(box.sizes().x() / cell) + 3;
  const int rows = static_cast<int>(box.sizes().y() / cell) + 3;
  const auto w = static_cast<std::size_t>(cols);
  std::vector<std::uint8_t> cellv(w * static_cast<std::size_t>(rows), 0);  // 1 occupied, 2 outside
  for (const auto& x : q) {
    const auto cx = static_cast<std::size_t>((x.x() - box.min().x()) / cell) + 1;
    const auto cy = static_cast<std::size_t>((x.y() - box.min().y()) / cell) + 1;
    cellv[cy * w + cx] = 1;
  }
  std::vector<std::size_t> stack{0};
  cellv[0] = 2;
  while (!stack.empty()) {
    const std::size_t k = stack.back();
    stack.pop_back();
    const std::size_t x = k % w, y = k / w;
    auto visit = [&](std::size_t nx, std::size_t ny) {
      std::uint8_t& v = cellv[ny * w + nx];
      if (v == 0) v = 2, stack.push_back(ny * w + nx);
    };
    if (x > 0) visit(x - 1, y);
    if (x + 1 < w) visit(x + 1, y);
    if (y > 0) visit(x, y - 1);
    if (y + 1 < static_cast<std::size_t>(rows)) visit(x, y + 1);
  }
  std::size_t occupied = 0, holes = 0;
  for (std::uint8_t v : cellv) occupied += v == 1, holes += v == 0;
  return occupied == 0 ? 0.0 : static_cast<double>(occupied) / static_cast<double>(occupied + holes);
}

// The support's own pieces (objects_on_plane's hull_min_share): the plane's
// inliers, image-connected (8-neighbours, any 3D gap: a table at a grazing
// angle stays one piece), those holding at least `share` of the inliers.
// Labelled on a flat padded grid (it runs every frame). Share 0 or an
// unorganized cloud: every inlier.
class SupportPieces {
 public:
  SupportPieces(const PointCloud& c, const PlaneEstimate& plane, double share) {
    if (!(share > 0) || c.height <= 1) return;
    // The inlier mask with a margin of one empty pixel all round: neighbours need no bounds test.
    const int cols = c.width + 2;
    const int rows = c.height + 2;
    std::vector<std::uint8_t> inlier(static_cast<std::size_t>(cols) * rows, 0);
    for (int v = 0, i = 0; v < c.height; ++v) {
      const std::size_t row = static_cast<std::size_t>(v + 1) * cols + 1;
      for (int u = 0; u < c.width; ++u, ++i) inlier[row + u] = plane.inlier_mask[static_cast<std::size_t>(i)];
    }
    // Label the 8-connected pieces, inliering their pixels.
    const std::ptrdiff_t w = cols;
    const std::ptrdiff_t around[8] = {-w - 1, -w, -w + 1, -1, 1, w - 1, w, w + 1};
    std::vector<int> label(inlier.size(), -1);
    std::vector<std::uint64_t> total;
    std::vector<std::size_t> stack;
    for (std::size_t start = 0; start < inlier.size(); ++start) {
      if (inlier[start] == 0 || label[start] >= 0) continue;
      const int id = static_cast<int>(total.size());
      total.push_back(0);
      label[start] = id;
      stack.assign(1, start);
      while (!stack.empty()) {
        const std::size_t k = stack.back();
        stack.pop_back();
        ++total.back();
        for (const std::ptrdiff_t d : around) {
          const auto nk = static_cast<std::size_t>(static_cast<std::ptrdiff_t>(k) + d);
          if (inlier[nk] > 0 && label[nk] < 0) label[nk] = id, stack.push_back(nk);
        }
      }
    }
    const std::uint64_t min_size =
        std::max<std::uint64_t>(1, static_cast<std::uint64_t>(share * static_cast<double>(plane.inliers)));
    keep_.assign(c.points.size(), 0);
    for (int v = 0, i = 0; v < c.height; ++v) {
      const std::size_t row = static_cast<std::size_t>(v + 1) * cols + 1;
      for (int u = 0; u < c.width; ++u, ++i) {
        const int l = label[row + u];
        keep_[static_cast<std::size_t>(i)] = l >= 0 && total[static_cast<std::size_t>(l)] >= min_size;
      }
    }
  }
  bool kept(int i) const { return keep_.empty() || keep_[static_cast<std::size_t>(i)] != 0; }

 private:
  std::vector<std::uint8_t> keep_;  ///< per pixel; empty: every inlier is kept
};

// Whether a cluster is a piece of a larger surface that the analysed volume
// cut (objects_on_plane's surface_share): a plane holds most of it, and near
// it (in the cluster's image box grown each way by half its longer side) that
// plane holds at least twice as many points outside the volume (`inside` 0)
// and off the support (`support` 0: the support's own band is no
// continuation) as in the cluster.
bool piece_of_surface(const PointCloud& c, const std::vector<int>& comp, const std::vector<std::uint8_t>& inside,
                      const std::vector<std::uint8_t>& support, double band, const PlaneObjectsOptions& o) {
  if (c.height <= 1 || static_cast<std::int64_t>(comp.size()) < 2 * o.min_points) return false;
  RansacOptions ro;
  ro.threshold = band;
  ro.min_inliers = o.min_points;
  ro.seed = static_cast<std::int64_t>(comp.size()) + 7;  // deterministic per cluster
  const PlaneEstimate q = ransac_plane(c, comp, ro);
  if (!q.found || static_cast<double>(q.inliers) < o.surface_share * static_cast<double>(comp.size())) return false;
  int u0 = c.width, u1 = -1, v0 = c.height, v1 = -1;
  for (int i : comp) {
    const int u = i % c.width, v = i / c.width;
    u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
  }
  const int grow = std::max(u1 - u0 + 1, v1 - v0 + 1) / 2;  // a strip's neighbourhood is as long as it
  u0 = std::max(0, u0 - grow), u1 = std::min(c.width - 1, u1 + grow);
  v0 = std::max(0, v0 - grow), v1 = std::min(c.height - 1, v1 + grow);
  const Vector3d qn(q.normal[0], q.normal[1], q.normal[2]);
  std::size_t outside = 0;
  for (int v = v0; v <= v1; ++v)
    for (int u = u0; u <= u1; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * c.width + u;
      if (inside[i] || support[i] || !std::isfinite(c.points[i][2])) continue;
      outside += std::abs(qn.dot(at(c, static_cast<int>(i))) + q.d) < band;
    }
  return outside >= 2 * q.inliers;
}

// Whether a cluster is a wall at the support's edge (objects_on_plane's
// wall_flatness): one vertical sheet (its thinnest principal direction within
// wall_tilt_deg of horizontal, its spread along it at most wall_flatness of
// the spread along the middle one) whose footprint runs along the support's
// hull (90 % of its points within wall_edge of the hull's boundary). The
// ratio needs no noise figure: a wall 10 cm tall seen with 8 mm of depth noise
// is 0.3, the visible arc of a mug or a bottle about 0.4-0.5. The edge keeps a
// tall box seen face-on (its top hidden) standing on the support: the support
// goes on around it.
bool vertical_sheet(const PointCloud& c, const std::vector<int>& comp, const Vector3d& n,
                    const PlaneObjectsOptions& o, const std::vector<Vector2d>& hull, const Vector3d& e1, const Vector3d& e2) {
  if (static_cast<std::int64_t>(comp.size()) < 2 * o.min_points) return false;
  const detail::Scatter sc = detail::scatter(c, comp);
  // Spreads ascending, each sqrt(N) times a standard deviation: only their ratio is used.
  const Eigen::Vector3d spread = sc.axes.eigenvalues().cwiseMax(0).cwiseSqrt();
  if (!(spread[1] > 0) || spread[0] > o.wall_flatness * spread[1]) return false;
  if (std::abs(n.dot(sc.axes.eigenvectors().col(0))) > std::sin(o.wall_tilt_deg * std::numbers::pi / 180.0)) return false;
  std::vector<double> inside;
  inside.reserve(comp.size());
  for (int i : comp) {
    const Vector3d p = at(c, i);
    inside.push_back(depth_in_convex(hull, {e1.dot(p), e2.dot(p)}));
  }
  return detail::quantile(inside, 0.9) <= o.wall_edge;
}

// Whether a cluster is the foot of something that does not rest on the
// support (objects_on_plane's beyond_share): it goes on, grid neighbour to
// grid neighbour under max_gap, into points the prism left out because they
// rise past max_height, or lie out past the support's hull where the support
// is not behind them either (their line of sight meets the plane outside the
// hull: a tote's wall leaning out, a robot's arm, a wall behind a desk), and
// at least beyond_share of the cluster's own points' worth of them rise above
// the cluster's top. Points whose line of sight meets the plane past the
// range cut (max_depth) do not count: the support may go on unseen there (a
// desk cut at 1 m). Nor do points below the band: the support's own edge.
// `stamp` marks the pixels one call has walked (the cluster's index + 1).
class Beyond {
 public:
  Beyond(const PointCloud& c, const std::vector<std::uint8_t>& prism, const PlaneEstimate& plane, const Vector3d& n,
         const Vector3d& e1, const Vector3d& e2, const std::vector<Vector2d>& hull, double min_height,
         const PlaneObjectsOptions& o)
      : c_(c), prism_(prism), plane_(plane), n_(n), e1_(e1), e2_(e2), hull_(hull), min_height_(min_height), o_(o),
        state_(c.points.size(), kUnknown), seen_(c.points.size(), 0) {}

  bool foot(const std::vector<int>& comp, int stamp) {
    const std::size_t limit =
        static_cast<std::size_t>(std::ceil(o_.beyond_share * static_cast<double>(comp.size())));
    // Only what rises past the cluster's own top counts: the rest of a wall
    // or an arm above its foot. A box whose top runs on past the visible
    // support's edge (the support behind it hidden by other boxes, or out of
    // view) goes on at its own height, not above it.
    double top = -std::numeric_limits<double>::infinity();
    for (int i : comp) top = std::max(top, n_.dot(at(c_, i)) + plane_.d);
    const double above = top + min_height_;
    const float gap2 = static_cast<float>(o_.max_gap * o_.max_gap);
    std::vector<int> stack(comp.begin(), comp.end());
    for (int i : comp) seen_[static_cast<std::size_t>(i)] = stamp;
    // The walk is bounded: a cluster beside a large left-out region (a wall
    // face) is judged from its neighbourhood, not by walking all of it.
    std::size_t count = 0, walked = 0;
    const std::size_t max_walk = 16 * comp.size();
    while (!stack.empty() && walked < max_walk) {
      const int i = stack.back();
      stack.pop_back();
      const int u = i % c_.width, v = i / c_.width;
      const auto& p = c_.points[static_cast<std::size_t>(i)];
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          const int uu = u + du, vv = v + dv;
          if ((du == 0 && dv == 0) || uu < 0 || vv < 0 || uu >= c_.width || vv >= c_.height) continue;
          const int j = vv * c_.width + uu;
          const auto js = static_cast<std::size_t>(j);
          if (seen_[js] == stamp || !out_of_prism(j)) continue;
          const auto& q = c_.points[js];
          const float dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
          if (dx * dx + dy * dy + dz * dz > gap2) continue;
          seen_[js] = stamp;
          ++walked;
          if (n_.dot(at(c_, j)) + plane_.d > above && ++count >= limit) return true;
          stack.push_back(j);
        }
    }
    return false;
  }

 private:
  enum : std::uint8_t { kUnknown, kNo, kYes };
  bool out_of_prism(int j) {
    std::uint8_t& s = state_[static_cast<std::size_t>(j)];
    if (s == kUnknown) s = classify(j) ? kYes : kNo;
    return s == kYes;
  }
  bool classify(int j) const {
    const auto js = static_cast<std::size_t>(j);
    if (prism_[js] || plane_.inlier_mask[js] || !std::isfinite(c_.points[js][2])) return false;
    const Vector3d p = at(c_, j);
    const double h = n_.dot(p) + plane_.d;
    if (h < min_height_) return false;
    if (h > o_.max_height) return true;
    if (inside_convex(hull_, {e1_.dot(p), e2_.dot(p)})) return false;
    // The line of sight from the camera (the origin) meets the plane at t p.
    const double np = n_.dot(p);
    if (!(np < 0)) return true;  // looking along or away from the plane: never meets it
    const Vector3d s = (-plane_.d / np) * p;
    // Past the range cut the support may go on unseen: no evidence either way.
    if (s[2] > static_cast<double>(c_.max_depth)) return false;
    return !inside_convex(hull_, {e1_.dot(s), e2_.dot(s)});
  }

  const PointCloud& c_;
  const std::vector<std::uint8_t>& prism_;
  const PlaneEstimate& plane_;
  const Vector3d n_, e1_, e2_;
  const std::vector<Vector2d>& hull_;
  const double min_height_;
  const PlaneObjectsOptions& o_;
  std::vector<std::uint8_t> state_;
  std::vector<int> seen_;
};

// A cluster of the prism, with the plane it stands on.
struct Found {
  std::vector<int> pixels;
  Vector3d n;
  double d;
  std::optional<double> top;  ///< level of a flat top face above the plane
  bool side = false;          ///< on a support seen edge-on (from_bases): seen from its side
};

// PlaneObjectsOptions::low_join: the low clusters one surface just out of the
// plane's band breaks into, joined. Only with the camera's noise model: a
// fixed band says nothing of where the noise's peaks reach.
void join_low_pieces(const PointCloud& c, const PlaneEstimate& plane, const Vector3d& n, double min_height,
                     const PlaneObjectsOptions& o, std::vector<Found>& found) {
  if (!c.camera.noise.known()) return;
  // Low clusters: their median height within the noise band of the cut.
  std::vector<int> label(c.points.size(), -1);
  std::vector<std::uint8_t> weak(c.points.size(), 0);
  std::size_t low = 0;
  int u0 = c.width, u1 = -1, v0 = c.height, v1 = -1;  // the low clusters' box in the image
  for (std::size_t k = 0; k < found.size(); ++k) {
    Found& f = found[k];
    if (f.side || f.n != n || f.pixels.empty()) continue;  // on the plane itself, not on a stacked support
    double z = 0;
    for (int i : f.pixels) z += c.points[static_cast<std::size_t>(i)][2];
    const double top = min_height + noise_band(c, plane, z / static_cast<double>(f.pixels.size()));
    std::size_t below = 0;  // the median within it: half its points at most that high
    for (int i : f.pixels) below += n.dot(at(c, i)) + plane.d <= top;
    if (2 * below < f.pixels.size()) continue;
    for (int i : f.pixels) {
      label[static_cast<std::size_t>(i)] = static_cast<int>(k), weak[static_cast<std::size_t>(i)] = 1;
      const int u = i % c.width, v = i / c.width;
      u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
    }
    ++low;
  }
  if (low < 2) return;
  // ... joined over what stands as high as they do, from half the cut
  // up to the noise band above it (not over what stands higher: an object
  // between two pieces does not join them).
  // Between them: inside their box in the image (a pixel of margin for
  // the density test below).
  u0 = std::max(0, u0 - 1), v0 = std::max(0, v0 - 1);
  u1 = std::min(c.width - 1, u1 + 1), v1 = std::min(c.height - 1, v1 + 1);
  for (int v = v0; v <= v1; ++v)
    for (int u = u0; u <= u1; ++u) {
      const auto i = static_cast<std::size_t>(v) * static_cast<std::size_t>(c.width) + static_cast<std::size_t>(u);
      if (weak[i] || !c.is_valid(static_cast<int>(i))) continue;
      const Vector3d p = at(c, static_cast<int>(i));
      const double h = n.dot(p) + plane.d;
      weak[i] = h >= 0.5 * min_height && h <= min_height + noise_band(c, plane, p.z());
    }
  // Only where that is a surface: a pixel with at least 5 of the 9 of
  // its 3x3 neighbourhood up too (a plate's pixels are, 96 % at 3 sigma;
  // a table's noise puts 1 in 10 up, alone).
  std::vector<std::uint8_t> dense(weak.size(), 0);
  for (int v = std::max(1, v0); v <= std::min(c.height - 2, v1); ++v)
    for (int u = std::max(1, u0); u <= std::min(c.width - 2, u1); ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * c.width + u;
      if (!weak[i]) continue;
      int up = 0;
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) up += weak[i + static_cast<std::size_t>(dv * c.width + du)];
      dense[i] = up >= 5 || label[i] >= 0;
    }
  std::vector<Found> joined;
  std::vector<std::uint8_t> taken(found.size(), 0);
  // From each low cluster's first pixel: only the surfaces holding one.
  std::vector<int> seeds;
  for (const Found& f : found)
    if (!f.pixels.empty() && label[static_cast<std::size_t>(f.pixels.front())] >= 0) seeds.push_back(f.pixels.front());
  for (const auto& comp : grid_components(c, dense, o.max_gap, 1, &seeds)) {
    std::vector<int> members;
    for (int i : comp) {
      const int k = label[static_cast<std::size_t>(i)];
      if (k >= 0 && !taken[static_cast<std::size_t>(k)]) taken[static_cast<std::size_t>(k)] = 1, members.push_back(k);
    }
    // ... and that surface is level: parallel to the support within
    // top_face_tolerance_deg (a plate's top; not the foot of a wall
    // rising through the same heights).
    const bool level = members.size() >= 2 && [&] {
      const detail::Scatter sc = detail::scatter(c, comp);
      const Vector3d normal = sc.axes.eigenvectors().col(0);
      return std::abs(normal.dot(n)) >= std::cos(o.top_face_tolerance_deg * std::numbers::pi / 180.0);
    }();
    if (!level) {
      for (int k : members) taken[static_cast<std::size_t>(k)] = 0;
      continue;
    }
    Found f{{}, n, plane.d, std::nullopt, false};
    for (int k : members) {
      auto& px = found[static_cast<std::size_t>(k)].pixels;
      f.pixels.insert(f.pixels.end(), px.begin(), px.end());
    }
    const TopFace face = top_face(c, f.pixels, n, plane.d, o);
    if (face.share_ok) f.top = face.level;
    joined.push_back(std::move(f));
  }
  if (!joined.empty()) {
    std::vector<Found> rest;
    for (std::size_t k = 0; k < found.size(); ++k)
      if (!taken[k]) rest.push_back(std::move(found[k]));
    for (auto& f : joined) rest.push_back(std::move(f));
    found = std::move(rest);
  }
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
  const SupportPieces pieces(c, plane, o.hull_min_share);
  std::vector<Vector2d> in2;
  std::size_t seen = 0;
  for (int i : c.valid) {
    if (!plane.inlier_mask[i] || !pieces.kept(i)) continue;
    if (seen++ % hull_stride != 0) continue;
    const Vector3d p = at(c, i);
    in2.emplace_back(e1.dot(p), e2.dot(p));
  }
  const std::vector<Vector2d> hull = convex_hull(std::move(in2));
  // Points within the plane's inlier band are the plane: min_height 0 takes
  // the band (fixed, or from the camera's noise model).
  const double min_height = o.min_height > 0 ? o.min_height : std::max(plane.band, 1e-4);
  // The prism: above the plane, below max_height, inside the hull.
  std::vector<std::uint8_t> mask(c.points.size(), 0);
  for (int i : c.valid) {
    if (plane.inlier_mask[i]) continue;
    const Vector3d p = at(c, i);
    const double h = n.dot(p) + plane.d;
    if (h < min_height || h > o.max_height) continue;
    if (!inside_convex(hull, {e1.dot(p), e2.dot(p)})) continue;
    mask[i] = 1;
  }
  // What stands out of the plane by less than its band, seen over patches:
  // each piece of it more than a chance excursion and an object's size by
  // itself, so that it does not only join stray points above the band into
  // a cluster.
  const std::vector<std::uint8_t> relief = relief_mask(c, plane, o.relief);
  if (!relief.empty())
    for (const auto& piece : grid_components(c, relief, o.max_gap, static_cast<std::size_t>(o.min_points)))
      if (visible_area(c, piece) >= o.min_area && relief_piece_kept(c, piece, o.relief))
        for (int i : piece) mask[static_cast<std::size_t>(i)] = 1;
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
  std::vector<Found> found;
  for (auto& comp : grid_components(c, mask, o.max_gap, static_cast<std::size_t>(o.min_points), nullptr,
                                          o.bridge_holes)) {
    if (visible_area(c, comp) < o.min_area) continue;
    TopFace face = top_face(c, comp, n, plane.d, o);
    if (face.plane.found && o.stack_min_height > 0 && face.plane.span[1] >= o.stack_min_span &&
        face.level >= o.stack_min_height && face_coverage(c, comp, face.plane) >= o.stack_min_coverage) {
      const PlaneEstimate& top = face.plane;
      const Vector3d tn(top.normal[0], top.normal[1], top.normal[2]);
      std::vector<std::uint8_t> on(c.points.size(), 0);
      for (int i : comp) {
        const double h = tn.dot(at(c, i)) + top.d;
        on[i] = !top.inlier_mask[i] && h >= min_height && h <= o.max_height;
      }
      auto parts = grid_components(c, on, o.max_gap, static_cast<std::size_t>(o.min_points), &comp, o.bridge_holes);
      std::erase_if(parts, [&](const std::vector<int>& part) { return visible_area(c, part) < o.min_area; });
      if (!parts.empty()) {
        for (auto& part : parts) {
          const TopFace pf = top_face(c, part, tn, top.d, o);
          found.push_back({std::move(part), tn, top.d, pf.share_ok ? std::optional(pf.level) : std::nullopt, false});
        }
        continue;
      }
    }
    const std::optional<double> top_level = face.share_ok ? std::optional(face.level) : std::nullopt;
    found.push_back({std::move(comp), n, plane.d, top_level, plane.from_bases});
  }
  if (o.low_join) join_low_pieces(c, plane, n, min_height, o, found);
  std::optional<Beyond> beyond;
  // A support inferred from the bases of what stands on it (a shelf's board
  // seen edge-on) is hardly seen: its hull says nothing about where it ends.
  if (o.beyond_share > 0 && !plane.from_bases) beyond.emplace(c, mask, plane, n, e1, e2, hull, min_height, o);
  int stamp = 0;
  for (const auto& [comp, fn, fd, ftop, side] : found) {
    ++stamp;
    if (o.border_margin > 0 && cut(comp)) continue;
    if (beyond && beyond->foot(comp, stamp)) continue;
    if (o.surface_share > 0 && piece_of_surface(c, comp, mask, plane.inlier_mask, min_height, o)) continue;
    if (o.wall_flatness > 0 && vertical_sheet(c, comp, fn, o, hull, e1, e2)) continue;
    DetectedObject obj = object_on_plane(c, comp, fn, fd, o.top_quantile, o.isotropy, o.outer, ftop, side);
    if (o.max_extent > 0 && obj.extent[0] > o.max_extent) continue;
    if (o.max_distance > 0 && Vector3d(obj.centroid[0], obj.centroid[1], obj.centroid[2]).norm() > o.max_distance)
      continue;
    out.objects.push_back(std::move(obj));
  }
  out.target = target_nearest_axis(out.objects);
  return out;
}

void PlaneObjectsOptions::visit(ParamVisitor& v) {
  v.field("min_height", min_height,
          "points nearer the plane are plane noise (m); 0 = the plane's inlier band (from the camera's "
          "noise model with ransac_plane threshold 0)",
          Limits::at_least(0));
  v.field("max_height", max_height, "ignore points farther above the plane (m)", Limits::at_least(0));
  v.field("max_gap", max_gap, "grid neighbours farther apart belong to different objects (m)",
          Limits::at_least(1e-4));
  v.field("bridge_holes", bridge_holes,
          "pixels without depth (dropouts, shadows, dropped mixed pixels) between two parts do not "
          "split them: a part joins the first pixel with depth past such a run, under max_gap");
  v.field("min_points", min_points, "smaller clusters are dropped", Limits::at_least(1));
  v.field("min_area", min_area,
          "clusters that show less area to the camera are dropped (m^2; each point counts its "
          "pixel's footprint z^2/(fx fy), so this means the same at any resolution and range)",
          Limits::at_least(0));
  v.field("top_quantile", top_quantile,
          "height quantile taken as the object's top when it has no flat top face",
          Limits::range(0.5, 1.0));
  v.field("hull_stride", hull_stride, "the plane's hull from every n-th inlier", Limits::range(1, 1000));
  v.field("hull_points", hull_points, "... and from at most about this many", Limits::at_least(16));
  v.field("hull_min_share", hull_min_share,
          "... of the inliers' image-connected pieces holding at least this share of them (0 = all): "
          "a coplanar scrap far off (the floor a tote stands on, seen past its wall) does not stretch "
          "the hull over what lies between",
          Limits::range(0.0, 0.5));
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
  v.field("stack_min_coverage", stack_min_coverage,
          "... and when that face is a surface: occupied / (occupied + enclosed holes) at least "
          "this, on cells twice the pixel footprint (not the rim of a mug or a bowl: a ring)",
          Limits::range(0.0, 1.0));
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
  v.field("surface_share", surface_share,
          "drop a cluster that is a flat sheet (this share of it on one plane) whose plane goes on "
          "outside the analysed volume nearby over as many points as it holds: a piece of a larger "
          "surface the prism cut (the floor at a door's foot); 0 = keep",
          Limits::range(0.0, 1.0));
  v.field("wall_flatness", wall_flatness,
          "drop a cluster that is one vertical sheet (its spread across, horizontal within "
          "wall_tilt_deg, at most this share of its spread along the middle axis) along the support's "
          "edge (wall_edge): a tote's or a cabinet's wall (0 = keep)",
          Limits::range(0.0, 1.0));
  v.field("wall_tilt_deg", wall_tilt_deg, "... the sheet's plane within this angle of vertical",
          Limits::range(0, 45));
  v.field("wall_edge", wall_edge,
          "... and 90 % of its footprint this near the support's hull boundary (m: a wall's taper and "
          "the plane's tilt error over its height)",
          Limits::at_least(0));
  v.field("beyond_share", beyond_share,
          "drop a cluster that goes on without a gap (max_gap) into points left out above max_height, "
          "or out past the support's hull where the support is not behind them, rising above its top, "
          "over this share of its own points: the foot of a wall, an arm, a bin's side, not an object "
          "on the support "
          "(0 = keep)",
          Limits::at_least(0));
  v.field("low_join", low_join,
          "join clusters whose median height lies within the noise band of min_height (the sparse "
          "peaks of one surface just out of the plane's band, a plate) where the pixels between them "
          "stand at least half min_height up");
  v.field("border_margin", border_margin,
          "drop objects with a pixel this close to the border of the valid depth: cut, box "
          "unreliable (px; 0 = keep)",
          Limits::at_least(0));
  relief.visit(v);
}

}  // namespace graspflow::perception
