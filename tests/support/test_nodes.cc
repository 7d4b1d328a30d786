#include "support/test_nodes.h"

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

}  // namespace graspflow::test
