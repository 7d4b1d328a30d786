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
  /// Over a w x h grid, in `storage` (kept between calls: a frame's tables
  /// are megabytes, which fresh pages make slow to touch).
  BoxSums(int w, int h, std::vector<Box>& storage) : w_(w), h_(h), t_(storage) {
    t_.assign((w + 1) * static_cast<std::size_t>(h + 1), Box{});
  }
  /// Adds x at cell k = v * w + u.
  void add(std::size_t k, double x) {
    Box& b = t_[k + k / static_cast<std::size_t>(w_) + static_cast<std::size_t>(w_) + 2];
    b.sum += x, b.sum2 += x * x, b.n += 1;
  }
  void clear() { std::fill(t_.begin(), t_.end(), Box{}); }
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
  std::vector<Box>& t_;
};

}  // namespace

int relief_radius(const ReliefOptions& o, double fx, double z) {
  return std::max(1, static_cast<int>(std::lround(0.5 * o.scale * fx / z)));
}

bool relief_piece_kept(const PointCloud& c, const std::vector<int>& piece, const ReliefOptions& o) {
  if (piece.empty()) return false;
  std::vector<float> z;
  z.reserve(piece.size());
  for (int i : piece) z.push_back(c.points[static_cast<std::size_t>(i)][2]);
  const auto mid = z.begin() + static_cast<std::ptrdiff_t>(z.size() / 2);
  std::nth_element(z.begin(), mid, z.end());
  const int r = relief_radius(o, c.camera.fx, *mid);
  return piece.size() >= 3u * static_cast<std::size_t>((2 * r + 1) * (2 * r + 1));
}

std::vector<std::uint8_t> relief_mask(const PointCloud& c, const PlaneEstimate& plane,
                                      const ReliefOptions& o) {
  std::vector<std::uint8_t> out;
  if (!o.enabled || !plane.found || plane.inlier_mask.size() != c.points.size()) return out;
  const int w = c.width, h = c.height;
  // Heights above the plane, positive towards the camera (at the origin).
  const double sign = plane.d >= 0 ? 1.0 : -1.0;
  const double nx = sign * plane.normal[0], ny = sign * plane.normal[1], nz = sign * plane.normal[2];
  const double nd = sign * plane.d;
  auto inlier = [&](std::size_t i) { return plane.inlier_mask[i] != 0 && c.points[i][2] == c.points[i][2]; };
  // The filter works on cells of s x s pixels, s such that its square spans
  // about five cells at the plane's median depth (of every 16th inlier): the
  // same filter, at a cost that does not grow with the resolution (VGA at
  // 35 cm: 4 x 4 pixel cells).
  std::vector<float> depths;
  std::size_t n_in = 0;
  for (int i : c.valid)
    if (plane.inlier_mask[static_cast<std::size_t>(i)] && n_in++ % 16 == 0) depths.push_back(c.points[i][2]);
  if (n_in < 64) return out;
  const auto mid_depth = depths.begin() + static_cast<std::ptrdiff_t>(depths.size() / 2);
  std::nth_element(depths.begin(), mid_depth, depths.end());
  const int s = std::max(1, relief_radius(o, c.camera.fx, *mid_depth) / 2);
  const int cw = (w + s - 1) / s, ch = (h + s - 1) / s;
  const double cfx = c.camera.fx / s;
  std::vector<int> col_cell(static_cast<std::size_t>(w));
  for (int u = 0; u < w; ++u) col_cell[static_cast<std::size_t>(u)] = u / s;
  // Visits every inlier with its cell and height, row by row (no division
  // per pixel: this is most of the work on a large grid).
  auto for_inliers = [&](auto&& f) {
    for (int v = 0; v < h; ++v) {
      const std::size_t row = static_cast<std::size_t>(v / s) * cw;
      for (int u = 0; u < w; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * w + u;
        if (!inlier(i)) continue;
        const auto& p = c.points[i];
        f(i, row + static_cast<std::size_t>(col_cell[static_cast<std::size_t>(u)]),
          nx * p[0] + ny * p[1] + nz * p[2] + nd);
      }
    }
  };
  const std::size_t n_cells = static_cast<std::size_t>(cw) * ch;
  // Scratch kept per thread between calls (the function runs concurrently
  // on several frames; each thread has its own).
  thread_local std::vector<double> cell_z, cell_n;
  thread_local std::vector<float> score, lift;
  thread_local std::vector<std::uint8_t> scored, mask, weak;
  thread_local std::vector<BoxSums::Box> all_storage, level_storage;
  cell_z.assign(n_cells, 0.0);
  cell_n.assign(n_cells, 0.0);
  for_inliers([&](std::size_t i, std::size_t k, double) {
    cell_z[k] += c.points[i][2];
    cell_n[k] += 1;
  });
  std::vector<int> cells;
  for (std::size_t k = 0; k < n_cells; ++k)
    if (cell_n[k] > 0) cells.push_back(static_cast<int>(k)), cell_z[k] /= cell_n[k];
  // Per cell: the filtered height above the local level, in units of the
  // local noise (the spread is then one figure across the plane). `skip`:
  // cells left out of the level (the first pass's relief, so a long bar does
  // not raise its own level).
  score.assign(n_cells, 0.0f);
  lift.assign(n_cells, 0.0f);
  scored.assign(n_cells, 0);
  BoxSums all(cw, ch, all_storage), level(cw, ch, level_storage);
  const double half_scale = 0.5 * o.scale * cfx, half_background = 0.5 * o.background * cfx;
  auto filter = [&](const std::vector<std::uint8_t>& skip) {
    all.clear();
    level.clear();
    for_inliers([&](std::size_t, std::size_t k, double x) {
      all.add(k, x);
      if (skip.empty() || !skip[k]) level.add(k, x);
    });
    all.integrate();
    level.integrate();
    std::vector<float> spread;
    spread.reserve(cells.size());
    for (int k : cells) {
      const auto kk = static_cast<std::size_t>(k);
      scored[kk] = 0;
      const int u = k % cw, v = k / cw;
      const double z = cell_z[kk];
      const int rs = std::max(1, static_cast<int>(half_scale / z + 0.5));
      const int rb = std::max(rs + 1, static_cast<int>(half_background / z + 0.5));
      const BoxSums::Box inner = all.box(u, v, rs);
      // A filter over fewer than half its pixels (at the plane's edge, beside
      // holes) is not the filter the spread describes.
      if (inner.n < 0.5 * (2.0 * rs + 1) * (2.0 * rs + 1) * s * s) continue;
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
      score[kk] = static_cast<float>(r / std::sqrt(var));
      lift[kk] = static_cast<float>(r);
      scored[kk] = 1;
      spread.push_back(std::abs(score[kk]));
    }
    if (spread.size() < 64) return 0.0;
    const auto mid = spread.begin() + static_cast<std::ptrdiff_t>(spread.size() / 2);
    std::nth_element(spread.begin(), mid, spread.end());
    return 1.4826 * static_cast<double>(*mid);
  };
  // Seeds at `sigmas` and min_height, grown over 8-connected cells at half
  // the significance (as an edge detector's hysteresis: the seed's
  // significance bounds the false alarms, the growth recovers the relief's
  // extent where noise dips).
  auto threshold = [&](double sigma) {
    mask.assign(n_cells, 0);
    weak.assign(n_cells, 0);
    std::vector<int> stack;
    for (int k : cells) {
      const auto kk = static_cast<std::size_t>(k);
      if (!scored[kk] || !(score[kk] > 0)) continue;
      if (score[kk] >= 0.5 * o.sigmas * sigma) weak[kk] = 1;
      if (score[kk] >= o.sigmas * sigma && lift[kk] >= o.min_height) mask[kk] = 1, stack.push_back(k);
    }
    const bool any = !stack.empty();
    while (!stack.empty()) {
      const int k = stack.back();
      stack.pop_back();
      const int u = k % cw, v = k / cw;
      for (int dv = -1; dv <= 1; ++dv)
        for (int du = -1; du <= 1; ++du) {
          const int nu = u + du, nv = v + dv;
          if (nu < 0 || nv < 0 || nu >= cw || nv >= ch) continue;
          const auto j = static_cast<std::size_t>(nv) * cw + nu;
          if (!weak[j] || mask[j]) continue;
          mask[j] = 1;
          stack.push_back(static_cast<int>(j));
        }
    }
    return any;
  };
  double sigma = filter({});
  if (!(sigma > 0)) return out;
  // Nothing stands out (the common case: a knob stands beyond the band, not
  // in it): no second pass.
  if (!threshold(sigma)) return out;
  // Once more with the level taken around what the first pass found.
  sigma = filter(mask);  // read before the second threshold rewrites it
  if (!(sigma > 0)) return out;
  threshold(sigma);
  out.assign(c.points.size(), 0);
  for_inliers([&](std::size_t i, std::size_t k, double) { out[i] = mask[k]; });
  return out;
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
