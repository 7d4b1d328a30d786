#include "perception/handle.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

#include "perception/boxes.h"
#include "perception/grid.h"
#include "perception/support.h"

namespace graspflow::perception {

namespace {

// sqrt of the variance along the object's major axis over that along its
// middle one, of the surface the points cover: each pixel is weighted by the
// area it sees (z^2), so that a bar going away from the camera, whose near end
// holds more pixels than its far end, is not read shorter than it is.
// `length` and `width`: sqrt(12) times the standard deviations along the
// major and the middle axis, the sides of a bar whose points spread evenly
// over it.
double spread_ratio(const PointCloud& c, const std::vector<int>& pixels, const DetectedObject& o,
                    double& length, double& width) {
  const Eigen::Vector3d major(o.axes[0][0], o.axes[0][1], o.axes[0][2]);
  const Eigen::Vector3d middle(o.axes[1][0], o.axes[1][1], o.axes[1][2]);
  double w = 0, m0 = 0, m1 = 0, s0 = 0, s1 = 0;
  for (int i : pixels) {
    const Eigen::Vector3d q(c.points[i][0], c.points[i][1], c.points[i][2]);
    const double a = q.z() * q.z(), x0 = q.dot(major), x1 = q.dot(middle);
    w += a;
    m0 += a * x0;
    m1 += a * x1;
    s0 += a * x0 * x0;
    s1 += a * x1 * x1;
  }
  if (w <= 0) return 0.0;
  const double v0 = s0 / w - (m0 / w) * (m0 / w), v1 = s1 / w - (m1 / w) * (m1 / w);
  length = std::sqrt(12.0 * std::max(v0, 0.0));
  width = std::sqrt(12.0 * std::max(v1, 0.0));
  return std::sqrt(std::max(v0, 0.0) / std::max(v1, 1e-12));
}

}  // namespace

using Eigen::Vector3d;

double noise_band(const PointCloud& c, const PlaneEstimate& plane, double z) {
  const DepthNoise& noise = c.camera.noise;
  return noise.known() ? 2.5 * noise.at(z) : plane.band;
}

std::optional<HandleCandidate> find_handle(const PointCloud& c, const PlaneEstimate& plane,
                                           const Gravity& g, const HandleOptions& o) {
  if (c.valid.empty()) return std::nullopt;
  const auto min_points = static_cast<std::size_t>(o.min_points);
  // "Above a plane": only a horizontal plane can support. When the most
  // prominent plane is horizontal it is the support; otherwise (say it is the
  // pot's own side) the support is the lowest horizontal level among the other
  // points (the counter), found from their heights. The side of a pot gives
  // points at every height; a horizontal surface gives a peak.
  std::optional<std::pair<Vector3d, double>> support;  // n . p + d = height above it
  if (plane.found && plane.orientation == Orientation::kHorizontal) {
    support.emplace(Vector3d(plane.normal[0], plane.normal[1], plane.normal[2]), plane.d);
  } else if (g.known) {
    const Vector3d up = -Vector3d(g.down[0], g.down[1], g.down[2]).normalized();
    std::vector<int> rest;
    rest.reserve(c.valid.size());
    for (int i : c.valid)
      if (!plane.found || !plane.inlier_mask[i]) rest.push_back(i);
    if (const auto level = lowest_level(c, rest, up, o.level_bin, min_points, o.level_contrast))
      support.emplace(up, -*level);
  }
  auto height_of = [&](int i) {
    return support->first.dot(Vector3d(c.points[i][0], c.points[i][1], c.points[i][2])) + support->second;
  };
  // Everything at least min_height above the support (the most prominent
  // plane's inliers included: a pot's curved side holds the handle's root).
  std::vector<std::uint8_t> above(c.points.size(), 0);
  for (int i : c.valid) {
    if (support && height_of(i) < o.min_height) continue;  // on, near or below it
    above[i] = 1;
  }
  std::vector<std::uint8_t> mask = above;
  // Thin parts: what an opening (erode, then dilate) removes that is thinner
  // than `thin` (in pixels at the median depth). A pot's body survives it; its
  // handle (1.4 cm thick seen from the side, 2.8 cm wide from above) does not.
  // Single-pixel holes (saturated pixels) are closed first.
  // One pass over what stands above the support: its depths (for the
  // opening's radius) and its box in the image (the opening's extent).
  const int w = c.width, h = c.height;
  int u0 = w, u1 = -1, v0 = h, v1 = -1;
  std::vector<float> depths;
  for (int i : c.valid) {
    if (!mask[i]) continue;
    depths.push_back(c.points[i][2]);
    const int u = i % w, v = i / w;
    u0 = std::min(u0, u), u1 = std::max(u1, u), v0 = std::min(v0, v), v1 = std::max(v1, v);
  }
  if (depths.empty()) return std::nullopt;
  const auto n_above = static_cast<double>(depths.size());
  std::nth_element(depths.begin(), depths.begin() + static_cast<std::ptrdiff_t>(depths.size() / 2), depths.end());
  const double z = depths[depths.size() / 2];
  const int r = std::max(1, static_cast<int>(std::ceil(0.5 * o.thin * c.camera.fx / z)));
  // Only the box around what stands above the support is filtered (r + 2
  // pixels of margin, clipped to the image: the result is the same as over the
  // whole image, where nothing is set outside it); on a table that is a small
  // part of the view.
  const int m = r + 2;
  u0 = std::max(0, u0 - m), v0 = std::max(0, v0 - m);
  u1 = std::min(w - 1, u1 + m), v1 = std::min(h - 1, v1 + m);
  const int bw = u1 - u0 + 1, bh = v1 - v0 + 1;
  std::vector<std::uint8_t> box(static_cast<std::size_t>(bw) * bh);
  for (int v = v0; v <= v1; ++v)
    for (int u = u0; u <= u1; ++u)
      box[static_cast<std::size_t>(v - v0) * bw + (u - u0)] = mask[static_cast<std::size_t>(v) * w + u];
  // Pixels without depth inside what stands above the support are unknown,
  // not background: shiny spots (a pot's steel) drop out in patches, and an
  // opening would eat a body riddled with them. They count as above where a
  // closing at the opening's scale covers them.
  std::vector<std::uint8_t> closed = erode(dilate(box, bw, bh, 1), bw, bh, 1);
  {
    const std::vector<std::uint8_t> wide = erode(dilate(closed, bw, bh, r), bw, bh, r);
    for (int v = v0; v <= v1; ++v)
      for (int u = u0; u <= u1; ++u) {
        const std::size_t b = static_cast<std::size_t>(v - v0) * bw + (u - u0);
        if (wide[b] && !std::isfinite(c.points[static_cast<std::size_t>(v) * w + u][2])) closed[b] = 1;
      }
  }
  const std::vector<std::uint8_t> body = dilate(erode(closed, bw, bh, r), bw, bh, r);
  for (int v = v0; v <= v1; ++v)
    for (int u = u0; u <= u1; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * w + u;
      mask[i] = mask[i] && !body[static_cast<std::size_t>(v - v0) * bw + (u - u0)];
    }
  const Vector3d up = g.known ? -Vector3d(g.down[0], g.down[1], g.down[2]) : Vector3d(0, -1, 0);
  // A handle is prominent among what stands above the support (at least
  // min_share of it: not a sliver of a shelf's or a crowded table's contents)
  // and sticks out of a body (at most max_share: an eraser lying on a book is
  // all there is above the table, and it is thin and elongated too).
  std::optional<HandleCandidate> best;
  // A handle sticks out of a body: it touches the body (a body pixel next to
  // it, within a gap in depth) at its root, one short end, and is free along
  // the rest of its outline. What the opening shaves off a body's ragged
  // edge is thin and elongated too, but lies along the body on a long side.
  // For a part of elongation e, one end is 1 / (2 (1 + e)) of its outline and
  // a long side e / (2 (1 + e)): a quarter lies between for every e >= 1.
  // Box-local index of an image pixel (-1 outside the filtered box, where
  // nothing is set: neither the part nor the body).
  auto in_box = [&](int u, int v) {
    return u < u0 || u > u1 || v < v0 || v > v1 ? std::ptrdiff_t{-1}
                                                : static_cast<std::ptrdiff_t>(v - v0) * bw + (u - u0);
  };
  const float gap2 = static_cast<float>(o.max_gap * o.max_gap);
  std::vector<std::uint8_t> part(box.size(), 0);  // the candidate's pixels, set and cleared per candidate
  // The shares of its outline touching (within a gap in depth) the body and
  // what lies below the height cut.
  struct Contact {
    double body = 0, below = 0;
  };
  auto contact_of = [&](const std::vector<int>& comp) {
    for (int i : comp) part[static_cast<std::size_t>(in_box(i % w, i / w))] = 1;
    std::size_t outline = 0, touching = 0, grounded = 0;
    for (int i : comp) {
      const int u = i % w, v = i / w;
      const int nu[4] = {u - 1, u + 1, u, u}, nv[4] = {v, v, v - 1, v + 1};
      for (int k = 0; k < 4; ++k) {
        const std::ptrdiff_t b = in_box(nu[k], nv[k]);
        if (b >= 0 && part[static_cast<std::size_t>(b)]) continue;
        ++outline;
        if (nu[k] < 0 || nv[k] < 0 || nu[k] >= w || nv[k] >= h) continue;
        const auto j = static_cast<std::size_t>(nv[k]) * w + nu[k];
        const auto& p = c.points[i];
        const auto& q = c.points[j];
        const float dx = p[0] - q[0], dy = p[1] - q[1], dz = p[2] - q[2];
        if (!std::isfinite(q[2]) || dx * dx + dy * dy + dz * dz > gap2) continue;
        if (b >= 0 && body[static_cast<std::size_t>(b)]) ++touching;
        else if (!above[j]) ++grounded;
      }
    }
    for (int i : comp) part[static_cast<std::size_t>(in_box(i % w, i / w))] = 0;
    if (outline == 0) return Contact{};
    return Contact{static_cast<double>(touching) / static_cast<double>(outline),
                   static_cast<double>(grounded) / static_cast<double>(outline)};
  };
  for (auto& comp : grid_components(c, mask, o.max_gap, min_points)) {
    // A thin part that reaches the image border goes on out of view: its
    // length and its root are unknown, so it is not judged a handle (a sliver
    // of the pot's rim at the edge of a close view won over the handle).
    if (std::any_of(comp.begin(), comp.end(), [&](int i) {
          const int u = i % w, v = i / w;
          return u == 0 || v == 0 || u == w - 1 || v == h - 1;
        }))
      continue;
    const DetectedObject obj = object_by_pca(c, comp, up);
    // Elongation from the spread along the axes: for a bar (points spread
    // evenly along its length and across it) the ratio of the standard
    // deviations is the ratio of its sides, as the end points' is; but a
    // stray pixel at an end or a side moves it little, where it moves the end
    // points fully (and the handle's flicker between frames with them).
    // The width likewise from the spread, not the end points: a phone's
    // smoothing leaves a halo of blended pixels along a handle's sides,
    // which put its extent over max_width (6-7.5 cm for a 3 cm handle seen
    // from above) while moving its spread little. The length is bounded
    // too: a handle is what a hand closes around, not the top strip of a
    // bin's wall or a shelf's edge (28-43 cm in the ARC tote's views).
    double length = 0.0, width = 0.0;
    const double elongation = spread_ratio(c, comp, obj, length, width);
    const double middle = std::max(width, 1e-3);
    if (elongation < o.min_elongation || middle > o.max_width) continue;
    if (o.max_length > 0 && length > o.max_length) continue;
    // It touches a body (at its root), and not along a long side. A box's
    // top above the height cut touches nothing: its body is below the cut.
    const Contact contact = contact_of(comp);
    if (contact.body <= 0.0 || contact.body > 0.25) continue;
    // And it is free below: what runs on down past the height cut over more
    // of its outline than one short end (1 / (2 (1 + e))) is the top of
    // something standing on the support (a bin's wall, a box's lid), not a
    // handle held up by its root.
    if (contact.below > 0.5 / (1.0 + elongation)) continue;
    // A handle stands clear of the height cut. A surface that lies at the cut
    // (an eraser's top on a book, 5 cm up) is cut into speckle by the noise,
    // and speckle is thin: a part whose median height is within the noise
    // band of the cut (2.5 sigma at its depth, the RANSAC band's width; the
    // band itself when the camera gives no noise model) is such a surface.
    if (support) {
      std::vector<double> heights;
      heights.reserve(comp.size());
      for (int i : comp) heights.push_back(height_of(i));
      std::nth_element(heights.begin(), heights.begin() + static_cast<std::ptrdiff_t>(heights.size() / 2),
                       heights.end());
      if (heights[heights.size() / 2] < o.min_height + noise_band(c, plane, obj.centroid[2])) continue;
    }
    const double fraction = static_cast<double>(comp.size()) / static_cast<double>(c.valid.size());
    if (fraction < o.min_fraction) continue;
    // A thin part that reaches the range cut (within a gap of it) may go on
    // past it: the sliver of something far that the cut left, not a handle.
    float farthest = 0.0f;
    for (int i : comp) farthest = std::max(farthest, c.points[i][2]);
    if (farthest >= c.max_depth - static_cast<float>(o.max_gap)) continue;
    const double share = static_cast<double>(comp.size()) / n_above;
    if (share < o.min_share || share > o.max_share) continue;
    if (!best || fraction > best->fraction) {
      best = HandleCandidate{};
      best->pixels = std::move(comp);
      best->fraction = fraction;
      best->centre = obj.centroid;
    }
  }
  if (!best) return best;
  // What the handle was found as: itself and the body it sticks out of (the
  // body's part joined to it in the image, from the pixels it touches). Its
  // nearest point is how near the evidence comes: the rule fails when the
  // body goes inside the camera's near limit, before the handle does.
  {
    std::vector<std::uint8_t> seen(box.size(), 0);
    std::vector<std::ptrdiff_t> stack;
    std::vector<float> zs;
    auto push_body_neighbours = [&](int u, int v) {
      const int nu[4] = {u - 1, u + 1, u, u}, nv[4] = {v, v, v - 1, v + 1};
      for (int k = 0; k < 4; ++k) {
        const std::ptrdiff_t b = in_box(nu[k], nv[k]);
        if (b < 0 || !body[static_cast<std::size_t>(b)] || seen[static_cast<std::size_t>(b)]) continue;
        seen[static_cast<std::size_t>(b)] = 1;
        stack.push_back(b);
      }
    };
    for (int i : best->pixels) {
      zs.push_back(c.points[static_cast<std::size_t>(i)][2]);
      push_body_neighbours(i % w, i / w);
    }
    while (!stack.empty()) {
      const std::ptrdiff_t b = stack.back();
      stack.pop_back();
      const int u = static_cast<int>(b % bw) + u0, v = static_cast<int>(b / bw) + v0;
      const float d = c.points[static_cast<std::size_t>(v) * w + u][2];
      if (std::isfinite(d)) zs.push_back(d);
      push_body_neighbours(u, v);
    }
    const auto half = static_cast<std::ptrdiff_t>(best->pixels.size() / 2);
    std::nth_element(zs.begin(), zs.begin() + half, zs.begin() + static_cast<std::ptrdiff_t>(best->pixels.size()));
    best->depth = zs[static_cast<std::size_t>(half)];
    best->nearest = *std::min_element(zs.begin(), zs.end());
  }
  best->above = std::move(above);
  best->up = {up.x(), up.y(), up.z()};
  // The opening also ate the handle's root (the body grew back over it): the
  // box may run on over the above-support points up to the opening's reach
  // beyond the thin part's ends, within half a gap of its tube.
  best->reach = o.thin;
  best->tube = o.max_gap / 2;
  return best;
}

DetectedObject handle_box(const PointCloud& c, const HandleCandidate& h) {
  const Vector3d up(h.up[0], h.up[1], h.up[2]);
  // The cross-section from the thin part alone (a square one: only the front
  // is seen); its length runs over the above-support points inside the
  // handle's tube.
  DetectedObject f = object_by_pca(c, h.pixels, up, true);
  const Vector3d centre(f.centroid[0], f.centroid[1], f.centroid[2]);
  const Vector3d major(f.axes[0][0], f.axes[0][1], f.axes[0][2]);
  const double tube = 0.5 * std::max(f.extent[1], f.extent[2]) + h.tube;
  const double reach = 0.5 * f.extent[0] + h.reach;
  double lo = -0.5 * f.extent[0], hi = 0.5 * f.extent[0];
  std::vector<int> grown;
  for (int i : c.valid) {
    if (!h.above[i]) continue;
    const Vector3d q = Vector3d(c.points[i][0], c.points[i][1], c.points[i][2]) - centre;
    const double along = q.dot(major);
    if (std::abs(along) > reach || (q - along * major).norm() > tube) continue;
    grown.push_back(i);
    lo = std::min(lo, along);
    hi = std::max(hi, along);
  }
  stretch_major(f, lo, hi, up);
  if (grown.size() > f.pixels.size()) f.pixels = std::move(grown);
  f.points = f.pixels.size();
  return f;
}

void HandleOptions::visit(ParamVisitor& v) {
  v.field("min_height", min_height, "handle at least this far above the support (m)", Limits::at_least(0));
  v.field("max_gap", max_gap, "grid neighbours farther apart split candidates (m)", Limits::at_least(1e-4));
  v.field("min_points", min_points, "smaller candidates are dropped", Limits::at_least(1));
  v.field("max_width", max_width,
          "handle's width across it at most (m): sqrt(12) x the standard deviation along its middle "
          "axis, a bar's width",
          Limits::at_least(0));
  v.field("max_length", max_length,
          "handle's length along it at most (m; sqrt(12) x the standard deviation along its major "
          "axis): hand-sized, a pot's or a pan's handle, not a bin's rim (0 = no limit)",
          Limits::at_least(0));
  v.field("thin", thin, "parts thinner than this in the image (m) are handle candidates",
          Limits::at_least(0.001));
  v.field("min_elongation", min_elongation,
          "length / width at least, from the spread (std) along the major and middle axes",
          Limits::at_least(1));
  v.field("min_fraction", min_fraction,
          "handle's share of valid points at least (0: off; a share of the image depends on the field of view)",
          Limits::range(0, 1));
  v.field("min_share", min_share,
          "handle at least this share of the points above the support (prominent among them)",
          Limits::range(0, 1));
  v.field("max_share", max_share,
          "handle at most this share of the points above the support (it sticks out of a body)",
          Limits::range(0, 1));
  v.field("level_bin", level_bin, "height bins when looking for the support's level (m)",
          Limits::at_least(1e-4));
  v.field("level_contrast", level_contrast,
          "a support level's bin holds this many times the points of the bins 2 away (a wall "
          "spreads evenly over heights)",
          Limits::at_least(1));
}

}  // namespace graspflow::perception
