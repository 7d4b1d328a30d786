#include "builtin/overlay_sink.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include <fmt/format.h>

#include "graspflow/output_file.h"
#include "graspflow/registry.h"
#include "io/png16.h"

namespace graspflow::sinks {

void RgbImage::set(int u, int v, std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  if (u < 0 || v < 0 || u >= width || v >= height) return;
  const std::size_t i = (static_cast<std::size_t>(v) * width + u) * 3;
  rgb[i] = r;
  rgb[i + 1] = g;
  rgb[i + 2] = b;
}

namespace {

bool project(const CameraIntrinsics& k, const Vec3& p, double& u, double& v) {
  if (!(p[2] > 1e-6)) return false;
  u = k.fx * p[0] / p[2] + k.cx;
  v = k.fy * p[1] / p[2] + k.cy;
  return std::isfinite(u) && std::isfinite(v);
}

using Rgb = std::array<std::uint8_t, 3>;
constexpr Rgb kWhite{255, 255, 255}, kPink{255, 105, 180}, kYellow{255, 220, 0}, kRed{200, 30, 30},
    kBlue{30, 30, 200}, kGrey{170, 170, 170};

void line(RgbImage& img, double u0, double v0, double u1, double v1, int scale, Rgb c = kWhite) {
  const int steps = static_cast<int>(std::max(std::abs(u1 - u0), std::abs(v1 - v0)) * scale) + 1;
  if (steps > 20000) return;  // a corner projected far away: not worth drawing
  for (int s = 0; s <= steps; ++s) {
    const double t = static_cast<double>(s) / steps;
    img.set(static_cast<int>(std::lround(((u0 + (u1 - u0) * t) + 0.5) * scale)),
            static_cast<int>(std::lround(((v0 + (v1 - v0) * t) + 0.5) * scale)), c[0], c[1], c[2]);
  }
}

void square(RgbImage& img, int cu, int cv, int r, Rgb c, bool filled) {
  for (int dv = -r; dv <= r; ++dv)
    for (int du = -r; du <= r; ++du)
      if (filled || std::abs(du) == r || std::abs(dv) == r) img.set(cu + du, cv + dv, c[0], c[1], c[2]);
}

// A 3x5 font, rows top to bottom, '#' set.
struct Glyph {
  char c;
  const char* rows;  // 15 characters
};
constexpr Glyph kFont[] = {
    {'0', "####.##.##.####"}, {'1', ".#.##..#..#.###"}, {'2', "###..#####..###"},
    {'3', "###..#.##..####"}, {'4', "#.##.####..#..#"}, {'5', "####..###..####"},
    {'6', "####..####.####"}, {'7', "###..#..#.#..#."}, {'8', "####.#####.####"},
    {'9', "####.####..####"}, {'a', ".#.#.#####.##.#"}, {'b', "##.#.###.#.###."},
    {'c', ".###..#..#...##"}, {'d', "##.#.##.##.###."}, {'e', "####..##.#..###"},
    {'f', "####..##.#..#.."}, {'g', ".###..#.##.#.##"}, {'h', "#.##.#####.##.#"},
    {'i', "###.#..#..#.###"}, {'j', "..#..#..##.#.#."}, {'k', "#.##.###.#.##.#"},
    {'l', "#..#..#..#..###"}, {'m', "#.########.##.#"}, {'n', "##.#.##.##.##.#"},
    {'o', ".#.#.##.##.#.#."}, {'p', "##.#.###.#..#.."}, {'q', ".#.#.##.####.##"},
    {'r', "##.#.###.#.##.#"}, {'s', ".###...#...###."}, {'t', "###.#..#..#..#."},
    {'u', "#.##.##.##.####"}, {'v', "#.##.##.##.#.#."}, {'w', "#.##.########.#"},
    {'x', "#.##.#.#.#.##.#"}, {'y', "#.##.#.#..#..#."}, {'z', "###..#.#.#..###"},
    {'.', ".............#."}, {':', "....#.....#...."}, {'-', "......###......"},
    {'_', "............###"}, {'/', "..#..#.#.#..#.."}, {'%', "#.#..#.#.#..#.#"},
    {' ', "..............."}, {'?', "###..#.##....#."},
};

const char* glyph_rows(char c) {
  if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  for (const Glyph& g : kFont)
    if (g.c == c) return g.rows;
  return glyph_rows('?');
}

void draw_caption(RgbImage& img, int top, int px, const OverlayCaption& cap, const Objects* objects) {
  const std::size_t n = objects ? objects->objects.size() : 0;
  std::string text = fmt::format("frame {}  {}", cap.frame, cap.mode);
  if (cap.mode != "none") text += fmt::format(" {:.2f}", cap.confidence);
  text += fmt::format("  objects {}", n);
  draw_text(img, 2 * px, top + 2 * px, text, px, kWhite);
  // Legend: a swatch and its name.
  int u = 2 * px;
  const int v = top + 9 * px;
  auto entry = [&](Rgb colour, std::string_view name, bool ring = false) {
    square(img, u + px, v + 2 * px, px + 1, colour, !ring);
    u = draw_text(img, u + 4 * px, v, name, px, kGrey) + 2 * px;
  };
  entry(kRed, "plane");
  entry(kBlue, "object");
  entry(kWhite, "box", true);
  entry(kYellow, "target", true);
  entry(kPink, "grasp 1");
  entry(kYellow, "2", true);
}

}  // namespace

int draw_text(RgbImage& img, int u, int v, std::string_view text, int px, std::array<std::uint8_t, 3> colour) {
  for (char ch : text) {
    const char* rows = glyph_rows(ch);
    for (int r = 0; r < 5; ++r)
      for (int k = 0; k < 3; ++k)
        if (rows[r * 3 + k] == '#')
          for (int dv = 0; dv < px; ++dv)
            for (int du = 0; du < px; ++du)
              img.set(u + k * px + du, v + r * px + dv, colour[0], colour[1], colour[2]);
    u += 4 * px;
  }
  return u;
}

RgbImage draw_overlay(const PointCloud& c, const PlaneEstimate* plane, const Objects* objects,
                      int scale, const OverlayCaption* caption, bool distinct) {
  RgbImage img;
  img.width = c.width * scale;
  // The caption band: two lines of 5-pixel text, `scale` image pixels per
  // font pixel, and a margin of 2 font pixels around and between them.
  const int text_px = std::max(1, scale);
  const int band = caption ? 16 * text_px : 0;
  img.height = c.height * scale + band;
  img.rgb.assign(static_cast<std::size_t>(img.width) * img.height * 3, 0);
  float lo = 1e30f, hi = -1e30f;
  for (int i : c.valid) {
    lo = std::min(lo, c.points[i][2]);
    hi = std::max(hi, c.points[i][2]);
  }
  std::vector<int> label(c.points.size(), 0);  // 1 plane, 2 + k object k
  if (plane && plane->found && plane->inlier_mask.size() == c.points.size())
    for (int i : c.valid)
      if (plane->inlier_mask[i]) label[i] = 1;
  if (objects)
    for (std::size_t k = 0; k < objects->objects.size(); ++k)
      for (int i : objects->objects[k].pixels)
        if (i >= 0 && static_cast<std::size_t>(i) < label.size()) label[i] = 2 + static_cast<int>(k);
  // With `distinct`, object k takes hue k of these (blue first), so that two
  // clusters side by side (one object split in two) read as two.
  constexpr std::array<Rgb, 8> kHues{{{40, 40, 255}, {0, 220, 220}, {60, 220, 60}, {230, 60, 230},
                                      {255, 150, 0}, {150, 80, 255}, {0, 150, 110}, {190, 190, 40}}};
  for (int i : c.valid) {
    const double t = hi > lo ? (hi - c.points[i][2]) / (hi - lo) : 0.5;
    const auto g = static_cast<std::uint8_t>(60 + 150 * t);
    std::uint8_t r = g, gg = g, b = g;
    if (label[i] == 1) r = static_cast<std::uint8_t>(120 + g / 2), gg = b = g / 5;  // red
    if (label[i] >= 2 && !distinct) {
      b = static_cast<std::uint8_t>(120 + g / 2), r = gg = g / 5;  // blue
    } else if (label[i] >= 2) {
      const Rgb& h = kHues[static_cast<std::size_t>(label[i] - 2) % kHues.size()];
      const double shade = 0.55 + 0.45 * t;  // nearer brighter, as the grey
      r = static_cast<std::uint8_t>(h[0] * shade), gg = static_cast<std::uint8_t>(h[1] * shade),
      b = static_cast<std::uint8_t>(h[2] * shade);
    }
    const int u = i % c.width, v = i / c.width;
    for (int dv = 0; dv < scale; ++dv)
      for (int du = 0; du < scale; ++du) img.set(u * scale + du, v * scale + dv, r, gg, b);
  }
  if (caption) draw_caption(img, c.height * scale, text_px, *caption, objects);
  if (!objects) return img;
  for (std::size_t n = 0; n < objects->objects.size(); ++n) {
    const DetectedObject& o = objects->objects[n];
    const Rgb edge = static_cast<int>(n) == objects->target ? kYellow : kWhite;
    // The 12 edges of the box.
    std::array<Vec3, 8> corner{};
    for (int k = 0; k < 8; ++k)
      for (int a = 0; a < 3; ++a) {
        double p = o.centroid[a];
        for (int ax = 0; ax < 3; ++ax)
          p += ((k >> ax) & 1 ? 0.5 : -0.5) * o.extent[ax] * o.axes[ax][a];
        corner[k][a] = p;
      }
    for (int k = 0; k < 8; ++k)
      for (int ax = 0; ax < 3; ++ax) {
        const int j = k ^ (1 << ax);
        if (j < k) continue;
        double u0, v0, u1, v1;
        if (project(c.camera, corner[k], u0, v0) && project(c.camera, corner[j], u1, v1))
          line(img, u0, v0, u1, v1, scale, edge);
      }
    // The two grasp points joined, the first a pink square and the second a
    // yellow ring drawn over it: two points one behind the other along the
    // view (a pot's handle seen end-on) still read as two.
    double gu[2], gv[2];
    bool seen[2];
    for (int k = 0; k < 2; ++k) seen[k] = project(c.camera, o.grasp[k], gu[k], gv[k]);
    if (seen[0] && seen[1]) line(img, gu[0], gv[0], gu[1], gv[1], scale, kPink);
    for (int k = 0; k < 2; ++k) {
      if (!seen[k]) continue;
      const int cu = static_cast<int>((gu[k] + 0.5) * scale), cv = static_cast<int>((gv[k] + 0.5) * scale);
      if (k == 0) square(img, cu, cv, scale, kPink, true);
      else square(img, cu, cv, scale + 2, kYellow, false);
    }
  }
  return img;
}

void OverlayPngNode::Params::visit(ParamVisitor& v) {
  v.field("dir", dir, "output folder (created)");
  v.field("every", every, "write every n-th frame", Limits::at_least(1));
  v.field("scale", scale, "output pixels per cloud pixel", Limits::range(1, 8));
  v.field("caption", caption, "a band below the image: frame, mode, confidence, objects, and the legend");
  v.field("distinct", distinct,
          "each object's points in a hue of its own (8, repeating) instead of all blue: one object "
          "split into several clusters shows as several colours");
}

NodeSpec OverlayPngNode::spec() {
  return NodeSpec("overlay_png",
                  "Writes Fig. 1-style PNGs: plane red, objects blue, boxes white (the target's "
                  "yellow), grasp points pink and yellow; a caption (frame, mode, confidence) and a "
                  "legend below; frame_NNNNNN_MODE.png.")
      .writes_files()
      .example(R"(- id: overlay
  type: overlay_png
  inputs: {cloud: cloud/cloud, plane: plane/plane, objects: gate/objects}
  params: {dir: out/overlay, every: 10, scale: 3})");
}

// Building only looks at the folder (validate must not create it); the run
// creates it when it starts.
OverlayPngNode::OverlayPngNode(const Params& p) : p_(p) { check_folder_creatable(p_.dir); }

void OverlayPngNode::start() { create_folder(p_.dir); }

void OverlayPngNode::consume(const FrameRecord& r, Context& ctx) {
  if (r.frame % static_cast<std::uint64_t>(p_.every) != 0) return;
  const PointCloud* cloud = ctx.get_if(kPorts.cloud);
  if (cloud == nullptr || cloud->width == 0) return;  // dropped or failed before the cloud
  const OverlayCaption caption{r.frame, r.mode, r.confidence};
  const RgbImage img = draw_overlay(*cloud, ctx.get_if(kPorts.plane), ctx.get_if(kPorts.objects), p_.scale,
                                    p_.caption ? &caption : nullptr, p_.distinct);
  sources::write_png_rgb(
      (std::filesystem::path(p_.dir) / fmt::format("frame_{:06d}_{}.png", r.frame, r.mode)).string(),
      img.width, img.height, img.rgb);
}
GRASPFLOW_REGISTER_NODE(OverlayPngNode);

}  // namespace graspflow::sinks
