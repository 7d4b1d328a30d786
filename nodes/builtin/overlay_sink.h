// overlay_png: writes the paper's Fig. 1 (right) style image per frame: depth
// in grey, the plane's inliers red, object points blue, object boxes white,
// grasp points pink.
//
// Example config:
//   - id: overlay
//     type: overlay_png
//     inputs: {cloud: cloud/cloud, plane: plane/plane, objects: gate/objects}
//     params: {dir: out/overlay, every: 10, scale: 3}
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "graspflow/node.h"
#include "messages/messages.h"

namespace graspflow::sinks {

struct RgbImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
  void set(int u, int v, std::uint8_t r, std::uint8_t g, std::uint8_t b);
};

/// Draws the overlay at `scale` pixels per cloud pixel.
RgbImage draw_overlay(const PointCloud& cloud, const PlaneEstimate* plane, const Objects* objects,
                      int scale);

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
