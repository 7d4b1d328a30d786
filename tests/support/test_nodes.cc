#include "support/test_nodes.h"

#include <cmath>

#include "graspflow/registry.h"

namespace graspflow::test {

const char* test_nodes_library() { return "graspflow_test_nodes"; }

void FaultNode::Params::visit(ParamVisitor& v) {
  v.field("frames", frames, "frame numbers on which the node throws");
  v.field("every", every, "also throw on every N-th frame (0 = never)", Limits::at_least(0));
  v.field("message", message, "exception message");
}
NodeSpec FaultNode::spec() {
  return NodeSpec("fault", "Passes its input through; throws on chosen frames (fault injection).")
      .concurrency(Concurrency::kUnlimited)
      .example(R"(- id: fault
  type: fault
  inputs: {in: source/value}
  params: {frames: [7], message: injected})");
}
void FaultNode::process(Context& ctx) {
  const auto frame = ctx.frame();
  bool fail = params_.every > 0 && frame % static_cast<std::uint64_t>(params_.every) == 0;
  for (double f : params_.frames) fail |= static_cast<std::uint64_t>(f) == frame;
  if (fail) throw NodeError(params_.message + " at frame " + std::to_string(frame));
  ctx.put(kPorts.out, ctx.share(kPorts.in));
}
GRASPFLOW_REGISTER_NODE(FaultNode);

void BlindBandMode::Params::visit(ParamVisitor& v) {
  v.field("min", min, "lower bound (inclusive)");
  v.field("max", max, "upper bound (exclusive)");
  v.field("blind_from", blind_from, "|value| at least this: the frame is not judged");
}
ModeSpec BlindBandMode::spec() {
  return ModeSpec("blind_band", "value in [min, max); |value| >= blind_from: not judged (tests)");
}
std::optional<double> BlindBandMode::score(Context& ctx) const {
  const double v = ctx.get(kPorts.value).value;
  if (v >= params_.min && v < params_.max && std::abs(v) < params_.blind_from) return 1.0;
  return std::nullopt;
}
bool BlindBandMode::judges(Context& ctx) const {
  return std::abs(ctx.get(kPorts.value).value) < params_.blind_from;
}
GRASPFLOW_REGISTER_MODE(BlindBandMode);

void ApproachBandMode::Params::visit(ParamVisitor& v) {
  v.field("near", near, "the near limit (m)");
  v.field("far", far, "upper bound (exclusive, m)");
}
ModeSpec ApproachBandMode::spec() {
  return ModeSpec("approach_band", "value (a distance) in [near, far); its clearance of near (tests)");
}
std::optional<double> ApproachBandMode::score(Context& ctx) const {
  const double v = ctx.get(kPorts.value).value;
  if (v >= params_.near && v < params_.far) return 1.0;
  return std::nullopt;
}
std::optional<Clearance> ApproachBandMode::clearance(Context& ctx) const {
  const double v = ctx.get(kPorts.value).value;
  return Clearance{v - params_.near, v};
}
GRASPFLOW_REGISTER_MODE(ApproachBandMode);

}  // namespace graspflow::test
