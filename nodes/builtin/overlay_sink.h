// overlay_png: writes the paper's Fig. 1 (right) style image per frame: depth
// in grey, the plane's inliers red, object points blue, object boxes white
// (the target's yellow), each object's grasp points joined by a line, the
// first a pink square and the second a yellow ring (so two points one behind
// the other are still two); below, a caption (frame, mode, confidence,
// objects) and a legend.
//
// Example config:
//   - id: overlay
//     type: overlay_png
//     inputs: {cloud: cloud/cloud, plane: plane/plane, objects: gate/objects}
//     params: {dir: out/overlay, every: 10, scale: 3}
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "graspflow/node.h"
#include "messages/messages.h"

namespace graspflow::sinks {

struct RgbImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
  void set(int u, int v, std::uint8_t r, std::uint8_t g, std::uint8_t b);
};

/// What the caption under an overlay says.
struct OverlayCaption {
  std::uint64_t frame = 0;
  std::string mode = "none";
  double confidence = 0.0;
};

/// Draws the overlay at `scale` pixels per cloud pixel; with a caption, a band
/// below the image holds it and the legend. `distinct` draws each object's
/// points in a hue of its own instead of all blue.
RgbImage draw_overlay(const PointCloud& cloud, const PlaneEstimate* plane, const Objects* objects,
                      int scale, const OverlayCaption* caption = nullptr, bool distinct = false);

/// Writes `text` with its top-left corner at (u, v), `px` image pixels per
/// font pixel (a 3x5 font: digits, a-z, space and . : - _ / %); returns the u
/// after it.
int draw_text(RgbImage& img, int u, int v, std::string_view text, int px, std::array<std::uint8_t, 3> colour);

/// Ports of OverlayPngNode.
struct OverlayPngPorts {
  OptionalInput<PointCloud> cloud{"cloud", "the organized cloud"};
  OptionalInput<PlaneEstimate> plane{"plane", "plane inliers drawn red"};
  OptionalInput<Objects> objects{"objects", "objects blue, boxes white, grasp pink"};
};
class OverlayPngNode final : public SinkNode, public WithPorts<OverlayPngPorts> {
 public:
  struct Params {
    std::string dir = "out/overlay";
    std::int64_t every = 1;
    int scale = 3;
    bool caption = true;
    bool distinct = false;
    void visit(ParamVisitor& v);
  };
  static NodeSpec spec();
  explicit OverlayPngNode(const Params& p);
  void start() override;
  void consume(const FrameRecord& record, Context& ctx) override;

 private:
  Params p_;
};

}  // namespace graspflow::sinks
