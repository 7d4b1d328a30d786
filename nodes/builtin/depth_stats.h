// depth_stats: summary numbers of a range image (valid fraction, mean and
// median depth of valid pixels), for inspecting sources and recordings.
//
// Example config:
//   - id: stats
//     type: depth_stats
//     inputs: {depth: source/depth}   # DepthFrame
#pragma once

#include "graspflow/node.h"
#include "messages/messages.h"

namespace graspflow::perception {

struct DepthSummary {
  double valid_fraction = 0.0;
  double mean = 0.0;    ///< metres, over valid pixels (0 when none)
  double median = 0.0;
};

/// Valid pixels have a finite depth > 0.
DepthSummary summarize_depth(const DepthFrame& frame);

/// Ports of DepthStatsNode.
struct DepthStatsPorts {
  Input<DepthFrame> depth{"depth", "range image"};
  Output<Scalar> valid_fraction{"valid_fraction", "fraction of valid pixels"};
  Output<Scalar> mean_depth{"mean_depth", "mean depth of valid pixels (m)"};
  Output<Scalar> median_depth{"median_depth", "median depth of valid pixels (m)"};
};
class DepthStatsNode final : public Node, public WithPorts<DepthStatsPorts> {
 public:
  using Params = NoParams;
  static NodeSpec spec();
  explicit DepthStatsNode(const Params&) {}
  void process(Context& ctx) override;
};

}  // namespace graspflow::perception
