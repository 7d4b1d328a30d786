#include "perception/boxes.h"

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
using detail::principal_axes_2d;
using detail::quantile;

namespace {
// A footprint's extent runs between these quantiles of its points along each
// axis (1st to 99th percentile): a few flying pixels at a silhouette do not
// stretch the box, a real edge (hundreds of points) is kept.
constexpr double kFootprintTrim = 0.01;
}  // namespace

void plane_basis(const Vector3d& n, Vector3d& e1, Vector3d& e2) {
  const Vector3d ref = std::abs(n.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY();
  e1 = n.cross(ref).normalized();
  e2 = n.cross(e1);
}

DetectedObject object_on_plane(const PointCloud& c, const std::vector<int>& pixels,
                               const Vector3d& n, double d, double top_q, double isotropy,
                               bool outer, std::optional<double> top_level, bool side_view) {
  Vector3d e1, e2;
  plane_basis(n, e1, e2);
  if (side_view) {
    // Seen from the side: the axes are across the view and along it (the
    // viewing ray laid on the plane), so the hidden depth is one axis.
    Vector3d m = Vector3d::Zero();
    for (int i : pixels) m += at(c, i);
    const Vector3d ray = m.normalized();
    const Vector3d view = ray - ray.dot(n) * n;
    if (view.norm() > 1e-6) e2 = view.normalized(), e1 = e2.cross(n).normalized();
  }
  std::vector<Vector2d> uv;
  std::vector<double> heights;
  uv.reserve(pixels.size());
  heights.reserve(pixels.size());
  for (int i : pixels) {
    const Vector3d p = at(c, i);
    uv.emplace_back(e1.dot(p), e2.dot(p));
    heights.push_back(n.dot(p) + d);
  }
  // Seen from the side the axes are across the view and along it, as set above.
  const auto [a_major, a_minor] =
      side_view ? std::pair{Vector2d(1, 0), Vector2d(0, 1)} : principal_axes_2d(uv);
  // Extents from the kFootprintTrim and 1 - kFootprintTrim quantiles: robust to
  // flying pixels at the rim.
  std::vector<double> s1, s2;
  s1.reserve(uv.size());
  s2.reserve(uv.size());
  for (const auto& q : uv) {
    s1.push_back(a_major.dot(q));
    s2.push_back(a_minor.dot(q));
  }
  const double lo1 = quantile(s1, kFootprintTrim), hi1 = quantile(s1, 1 - kFootprintTrim);
  double lo2 = quantile(s2, kFootprintTrim), hi2 = quantile(s2, 1 - kFootprintTrim);
  // Seen from the side, only the front shows: the footprint runs from it
  // away from the camera as deep as it is wide (a square or round base). The
  // front is the median of the visible surface along the view (a low quantile
  // would sit the depth noise's tail nearer; a round side's median lies
  // only ~0.13 radius behind its front).
  if (side_view) lo2 = quantile(s2, 0.5), hi2 = lo2 + (hi1 - lo1);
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
  if (side_view) {
    // The hand approaches along the view and closes across it.
    minor = major;
    grasp_width = len_major;
  } else if (len_major > 0 && len_minor / len_major > isotropy) {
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
  const detail::Scatter sc = detail::scatter(c, pixels);
  const Vector3d& mean = sc.mean;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>& es = sc.axes;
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
}  // namespace graspflow::perception
