#include "builtin/depth_stats.h"

#include <algorithm>
#include <cmath>

#include "graspflow/registry.h"

namespace graspflow::perception {

DepthSummary summarize_depth(const DepthFrame& frame) {
  DepthSummary s;
  std::vector<float> valid;
  valid.reserve(frame.depth.size());
  for (float d : frame.depth)
    if (std::isfinite(d) && d > 0) valid.push_back(d);
  if (frame.depth.empty() || valid.empty()) return s;
  s.valid_fraction = static_cast<double>(valid.size()) / static_cast<double>(frame.depth.size());
  double sum = 0;
  for (float d : valid) sum += d;
  s.mean = sum / static_cast<double>(valid.size());
  auto mid = valid.begin() + static_cast<std::ptrdiff_t>(valid.size() / 2);
  std::nth_element(valid.begin(), mid, valid.end());
  s.median = *mid;
  return s;
}

NodeSpec DepthStatsNode::spec() {
  return NodeSpec("depth_stats", "Valid fraction, mean and median depth of a range image.")
      .concurrency(Concurrency::kUnlimited)
      .example(R"(- id: stats
  type: depth_stats
  inputs: {depth: source/depth})");
}

void DepthStatsNode::process(Context& ctx) {
  const DepthSummary s = summarize_depth(ctx.get(kPorts.depth));
  ctx.put(kPorts.valid_fraction, Scalar{s.valid_fraction});
  ctx.put(kPorts.mean_depth, Scalar{s.mean});
  ctx.put(kPorts.median_depth, Scalar{s.median});
}
GRASPFLOW_REGISTER_NODE(DepthStatsNode);

}  // namespace graspflow::perception
