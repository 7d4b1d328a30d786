// depth_stats: summary numbers of a range image (valid fraction, mean and
// median depth of valid pixels), for inspecting sources and recordings.
//
// Example config:
//   - id: stats
//     type: depth_stats
//     inputs: {depth: source/depth}   # DepthFrame
#pragma once

#include "graspflow/node.h"
#include "perception/messages.h"

namespace graspflow::perception {

struct DepthSummary {
  double valid_fraction = 0.0;
  double mean = 0.0;    ///< metres, over valid pixels (0 when none)
  double median = 0.0;
};

/// Valid pixels have a finite depth > 0.
DepthSummary summarize_depth(const DepthFrame& frame);

class DepthStatsNode final : public Node {
 public:
  static constexpr Input<DepthFrame> kDepth{"depth", "range image"};
  static constexpr Output<Scalar> kValid{"valid_fraction", "fraction of valid pixels"};
  static constexpr Output<Scalar> kMean{"mean_depth", "mean depth of valid pixels (m)"};
  static constexpr Output<Scalar> kMedian{"median_depth", "median depth of valid pixels (m)"};
  using Params = NoParams;
  static NodeSpec spec();
  explicit DepthStatsNode(const Params&) {}
  void process(Context& ctx) override;
};

}  // namespace graspflow::perception
