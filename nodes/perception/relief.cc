#include "perception/relief.h"

#include <algorithm>
#include <cmath>

namespace graspflow::perception {

namespace {

// Summed-area tables of a value, its square and a count over the grid, for
// box means and variances of any radius in O(1).
class BoxSums {
 public:
  struct Box {
    double sum = 0, sum2 = 0, n = 0;
    Box operator-(const Box& o) const { return {sum - o.sum, sum2 - o.sum2, n - o.n}; }
  };
  BoxSums(int w, int h) : w_(w), h_(h), t_((w + 1) * static_cast<std::size_t>(h + 1)) {}
  void add(int u, int v, double x) {
    Box& b = t_[idx(u + 1, v + 1)];
    b.sum += x, b.sum2 += x * x, b.n += 1;
  }
  void integrate() {
    for (int v = 1; v <= h_; ++v)
      for (int u = 1; u <= w_; ++u) {
        Box& b = t_[idx(u, v)];
        const Box &l = t_[idx(u - 1, v)], &t = t_[idx(u, v - 1)], &lt = t_[idx(u - 1, v - 1)];
        b.sum += l.sum + t.sum - lt.sum;
        b.sum2 += l.sum2 + t.sum2 - lt.sum2;
        b.n += l.n + t.n - lt.n;
      }
  }
  /// Over the square of radius r around (u, v), clipped to the grid.
  Box box(int u, int v, int r) const {
    const int a = std::max(0, u - r), b = std::max(0, v - r);
    const int c = std::min(w_, u + r + 1), d = std::min(h_, v + r + 1);
    const Box &cd = t_[idx(c, d)], &ad = t_[idx(a, d)], &cb = t_[idx(c, b)], &ab = t_[idx(a, b)];
    return {cd.sum - ad.sum - cb.sum + ab.sum, cd.sum2 - ad.sum2 - cb.sum2 + ab.sum2, cd.n - ad.n - cb.n + ab.n};
  }

 private:
  std::size_t idx(int u, int v) const { return static_cast<std::size_t>(v) * (w_ + 1) + u; }
  int w_, h_;
  std::vector<Box> t_;
};

}  // namespace

int relief_radius(const ReliefOptions& o, double fx, double z) {
  return std::max(1, static_cast<int>(std::lround(0.5 * o.scale * fx / z)));
}

bool relief_piece_kept(const PointCloud& c, const std::vector<int>& piece, const ReliefOptions& o,
                       double min_area) {
  if (piece.empty()) return false;
  std::vector<float> z;
  z.reserve(piece.size());
  double area = 0;
  for (int i : piece) {
    const float d = c.points[static_cast<std::size_t>(i)][2];
    z.push_back(d);
    area += static_cast<double>(d) * d / (c.camera.fx * c.camera.fy);
  }
  const auto mid = z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2);
  std::nth_element(z.begin(), mid, z.end());
  const int r = relief_radius(o, c.camera.fx, *mid);
  return area >= min_area && piece.size() >= 3u * static_cast<std::size_t>((2 * r + 1) * (2 * r + 1));
}

std::vector<std::uint8_t> relief_mask(const PointCloud& c, const PlaneEstimate& plane,
                                      const ReliefOptions& o) {
  std::vector<std::uint8_t> out;
  if (!o.enabled || !plane.found || plane.inlier_mask.size() != c.points.size()) return out;
  const int w = c.width, h = c.height;
  // Heights above the plane, positive towards the camera (at the origin).
  const double sign = plane.d >= 0 ? 1.0 : -1.0;
  auto height = [&](int i) {
    const auto& p = c.points[static_cast<std::size_t>(i)];
    return sign * (plane.normal[0] * p[0] + plane.normal[1] * p[1] + plane.normal[2] * p[2] + plane.d);
  };
  std::vector<int> in;
  for (int i : c.valid)
    if (plane.inlier_mask[static_cast<std::size_t>(i)]) in.push_back(i);
  if (in.size() < 64) return out;
  // Per inlier: the filtered height above the local level, in units of the
  // local noise (the spread is then one figure across the plane). `skip`:
  // pixels left out of the level (the first pass's relief, so a long bar
  // does not raise its own level).
  std::vector<float> score(in.size(), 0.0f), lift(in.size(), 0.0f);
  std::vector<std::uint8_t> scored(in.size(), 0);
  auto filter = [&](const std::vector<std::uint8_t>& skip) {
    BoxSums all(w, h), level(w, h);
    for (int i : in) {
      const double x = height(i);
      all.add(i % w, i / w, x);
      if (skip.empty() || !skip[static_cast<std::size_t>(i)]) level.add(i % w, i / w, x);
    }
    all.integrate();
    level.integrate();
    std::vector<float> spread;
    spread.reserve(in.size());
    for (std::size_t k = 0; k < in.size(); ++k) {
      scored[k] = 0;
      const int i = in[k], u = i % w, v = i / w;
      const double z = c.points[static_cast<std::size_t>(i)][2];
      const int rs = relief_radius(o, c.camera.fx, z);
      const int rb = std::max(rs + 1, static_cast<int>(std::lround(0.5 * o.background * c.camera.fx / z)));
      const BoxSums::Box inner = all.box(u, v, rs);
      // A filter over fewer than half its pixels (at the plane's edge, beside
      // holes) is not the filter the spread describes.
      if (inner.n < 0.5 * (2.0 * rs + 1) * (2.0 * rs + 1)) continue;
      // The level, and the pixels' spread about it, from the ring around the
      // filter, so the relief does not raise its own background. The spread
      // is the noise here (a ToF camera's falls off towards the image's
      // corners with the light); the depth model says only how it grows with z.
      const BoxSums::Box ring = level.box(u, v, rb) - level.box(u, v, rs);
      if (ring.n < 8) continue;
      const double mean = ring.sum / ring.n;
      const double var = std::max(0.0, ring.sum2 / ring.n - mean * mean);
      if (!(var > 0)) continue;
      const double r = inner.sum / inner.n - mean;
      score[k] = static_cast<float>(r / std::sqrt(var));
      lift[k] = static_cast<float>(r);
      scored[k] = 1;
      spread.push_back(std::abs(score[k]));
    }
    if (spread.size() < 64) return 0.0;
    const auto mid = spread.begin() + static_cast<std::ptrdiff_t>(spread.size() / 2);
    std::nth_element(spread.begin(), mid, spread.end());
    return 1.4826 * static_cast<double>(*mid);
  };
  // Seeds at `sigmas` and min_height, grown over 8-connected inliers at half
  // the significance (as an edge detector's hysteresis: the seed's
  // significance bounds the false alarms, the growth recovers the relief's
  // extent where noise dips).
  auto threshold = [&](double sigma) {
    std::vector<std::uint8_t> mask(c.points.size(), 0), weak(c.points.size(), 0);
    std::vector<int> stack;
    for (std::size_t k = 0; k < in.size(); ++k) {
      if (!scored[k] || !(score[k] > 0)) continue;
      const auto i = static_cast<std::size_t>(in[k]);
      if (score[k] >= 0.5 * o.sigmas * sigma) weak[i] = 1;
      if (score[k] >= o.sigmas * sigma && lift[k] >= o.min_height) mask[i] = 1, stack.push_back(in[k]);
    }
    while (!stack.empty()) {
      const int i = stack.back();
      stack.pop_back();
      const int u = i % w, v = i / w;
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          const int nu = u + du, nv = v + dv;
          if (nu < 0 || nv < 0 || nu >= w || nv >= h) continue;
          const auto j = static_cast<std::size_t>(nv) * w + nu;
          if (!weak[j] || mask[j]) continue;
          mask[j] = 1;
          stack.push_back(static_cast<int>(j));
        }
    }
    return mask;
  };
  double sigma = filter({});
  if (!(sigma > 0)) return out;
  out = threshold(sigma);
  // Once more with the level taken around what the first pass found.
  sigma = filter(out);
  if (!(sigma > 0)) return {};
  return threshold(sigma);
}

void ReliefOptions::visit(ParamVisitor& v) {
  v.field("relief", enabled,
          "also find relief within the plane's inlier band: inliers whose mean height over a "
          "relief_scale square stands out of the local level by relief_sigmas of its spread "
          "(a flush handle, a light switch)");
  v.field("relief_scale", scale, "the narrowest relief looked for (m): the filter's width",
          Limits::range(0.002, 0.2));
  v.field("relief_background", background,
          "the plane's local level is the mean over a square this wide (m)", Limits::range(0.01, 1.0));
  v.field("relief_min_height", min_height,
          "... and by at least this much (m): less is no grip for a finger (a ToF camera's "
          "multipath and edge bleeding leave 1-2 mm of significant relief beside a handle)",
          Limits::range(0.0, 0.05));
  v.field("relief_sigmas", sigmas,
          "significance: the filtered height's robust spread over the plane (median absolute "
          "deviation), times this",
          Limits::range(1.0, 100.0));
}

}  // namespace graspflow::perception
