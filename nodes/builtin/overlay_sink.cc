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

void line(RgbImage& img, double u0, double v0, double u1, double v1, int scale) {
  const int steps = static_cast<int>(std::max(std::abs(u1 - u0), std::abs(v1 - v0)) * scale) + 1;
  if (steps > 20000) return;  // a corner projected far away: not worth drawing
  for (int s = 0; s <= steps; ++s) {
    const double t = static_cast<double>(s) / steps;
    img.set(static_cast<int>(std::lround(((u0 + (u1 - u0) * t) + 0.5) * scale)),
            static_cast<int>(std::lround(((v0 + (v1 - v0) * t) + 0.5) * scale)), 255, 255, 255);
  }
}

}  // namespace

RgbImage draw_overlay(const PointCloud& c, const PlaneEstimate* plane, const Objects* objects,
                      int scale) {
  RgbImage img;
  img.width = c.width * scale;
  img.height = c.height * scale;
  img.rgb.assign(static_cast<std::size_t>(img.width) * img.height * 3, 0);
  float lo = 1e30f, hi = -1e30f;
  for (int i : c.valid) {
    lo = std::min(lo, c.points[i][2]);
    hi = std::max(hi, c.points[i][2]);
  }
  std::vector<std::uint8_t> label(c.points.size(), 0);  // 1 plane, 2 object
  if (plane && plane->found && plane->inlier_mask.size() == c.points.size())
    for (int i : c.valid)
      if (plane->inlier_mask[i]) label[i] = 1;
  if (objects)
    for (const auto& o : objects->objects)
      for (int i : o.pixels)
        if (i >= 0 && static_cast<std::size_t>(i) < label.size()) label[i] = 2;
  for (int i : c.valid) {
    const double t = hi > lo ? (hi - c.points[i][2]) / (hi - lo) : 0.5;
    const auto g = static_cast<std::uint8_t>(60 + 150 * t);
    std::uint8_t r = g, gg = g, b = g;
    if (label[i] == 1) r = static_cast<std::uint8_t>(120 + g / 2), gg = b = g / 5;  // red
    if (label[i] == 2) b = static_cast<std::uint8_t>(120 + g / 2), r = gg = g / 5;  // blue
    const int u = i % c.width, v = i / c.width;
    for (int dv = 0; dv < scale; ++dv)
      for (int du = 0; du < scale; ++du) img.set(u * scale + du, v * scale + dv, r, gg, b);
  }
  if (!objects) return img;
  for (const auto& o : objects->objects) {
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
          line(img, u0, v0, u1, v1, scale);
      }
    for (const auto& g : o.grasp) {
      double u, v;
      if (!project(c.camera, g, u, v)) continue;
      const int cu = static_cast<int>((u + 0.5) * scale), cv = static_cast<int>((v + 0.5) * scale);
      for (int dv = -scale; dv <= scale; ++dv)
        for (int du = -scale; du <= scale; ++du) img.set(cu + du, cv + dv, 255, 105, 180);
    }
  }
  return img;
}

void OverlayPngNode::Params::visit(ParamVisitor& v) {
  v.field("dir", dir, "output folder (created)");
  v.field("every", every, "write every n-th frame", Limits::at_least(1));
  v.field("scale", scale, "output pixels per cloud pixel", Limits::range(1, 8));
}

NodeSpec OverlayPngNode::spec() {
  return NodeSpec("overlay_png",
                  "Writes Fig. 1-style PNGs: plane red, objects blue, boxes white, grasp points "
                  "pink; frame_NNNNNN_MODE.png.")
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
  const RgbImage img = draw_overlay(*cloud, ctx.get_if(kPorts.plane), ctx.get_if(kPorts.objects), p_.scale);
  sources::write_png_rgb(
      (std::filesystem::path(p_.dir) / fmt::format("frame_{:06d}_{}.png", r.frame, r.mode)).string(),
      img.width, img.height, img.rgb);
}
GRASPFLOW_REGISTER_NODE(OverlayPngNode);

}  // namespace graspflow::sinks
