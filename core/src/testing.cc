#include "graspflow/testing.h"

#include "graspflow/registry.h"
#include "internal.h"

namespace graspflow::testing {

struct NodeHarness::Impl {
  const NodeType* type = nullptr;
  std::unique_ptr<Node> node;
  detail::FrameState frame;
  detail::PortBinding binding;
  bool started = false;
};

NodeHarness::NodeHarness(const std::string& type, const std::string& params_yaml)
    : impl_(std::make_unique<Impl>()) {
  std::vector<Diagnostic> diags;
  const SourceLocation where{"<harness " + type + ">", 0, 0};
  impl_->type = Registry::instance().node(type);
  if (impl_->type == nullptr) {
    diags.push_back({where, "", "unknown node type '" + type + "'"});
    throw GraphError(diags);
  }
  std::map<std::string, detail::YamlParamReader::Value> values;
  try {
    values = detail::param_values(YAML::Load(params_yaml), where.file, &diags, type);
    if (!diags.empty()) throw GraphError(diags);
  } catch (const YAML::Exception& e) {
    diags.push_back({where, "", "bad YAML: " + e.msg});
    throw GraphError(diags);
  }
  detail::YamlParamReader reader(values, type, diags);
  const NodeFactory factory = detail::create_from(*impl_->type, reader);
  if (!factory) throw GraphError(diags);
  impl_->node = factory();
  int slot = 0;
  for (const auto& p : impl_->type->spec.inputs())
    impl_->binding.inputs.push_back({p.key, p.name, slot++, {}});
  for (const auto& p : impl_->type->spec.outputs())
    impl_->binding.outputs.push_back({p.key, p.name, slot++, {}});
  impl_->frame.slots.resize(slot);
}

NodeHarness::~NodeHarness() = default;

const NodeSpec& NodeHarness::spec() const { return impl_->type->spec; }

NodeHarness& NodeHarness::set_frame(std::uint64_t frame, double stamp) {
  impl_->frame.seq = frame;
  impl_->frame.stamp = stamp;
  return *this;
}

void NodeHarness::set_raw(const std::string& input, const char* type,
                          std::shared_ptr<const void> value) {
  for (std::size_t i = 0; i < impl_->binding.inputs.size(); ++i) {
    if (impl_->binding.inputs[i].name != input) continue;
    if (impl_->type->spec.inputs()[i].type != type)
      throw std::invalid_argument("input '" + input + "' takes " +
                                  impl_->type->spec.inputs()[i].type + ", not " + type);
    impl_->frame.slots[impl_->binding.inputs[i].slot] = std::move(value);
    return;
  }
  throw std::invalid_argument("node type '" + impl_->type->spec.type() + "' has no input '" +
                              input + "'");
}

const void* NodeHarness::output_raw(const std::string& port, const char* type) const {
  for (std::size_t i = 0; i < impl_->binding.outputs.size(); ++i) {
    if (impl_->binding.outputs[i].name != port) continue;
    if (impl_->type->spec.outputs()[i].type != type)
      throw std::invalid_argument("output '" + port + "' is " +
                                  impl_->type->spec.outputs()[i].type + ", not " + type);
    return impl_->frame.slots[impl_->binding.outputs[i].slot].get();
  }
  throw std::invalid_argument("node type '" + impl_->type->spec.type() + "' has no output '" +
                              port + "'");
}

bool NodeHarness::run() {
  Context ctx(impl_->frame, impl_->binding);
  if (auto* source = dynamic_cast<SourceNode*>(impl_->node.get())) return source->pull(ctx);
  impl_->node->process(ctx);
  return true;
}

void NodeHarness::consume(const FrameRecord& record) {
  auto* sink = dynamic_cast<SinkNode*>(impl_->node.get());
  if (sink == nullptr) throw std::logic_error("consume: not a sink node");
  if (!impl_->started) {  // as a run does, before the first frame
    sink->start();
    impl_->started = true;
  }
  Context ctx(impl_->frame, impl_->binding);
  sink->consume(record, ctx);
}

void NodeHarness::close() {
  if (auto* sink = dynamic_cast<SinkNode*>(impl_->node.get())) sink->close();
}

void NodeHarness::clear() {
  for (auto& s : impl_->frame.slots) s.reset();
}

}  // namespace graspflow::testing
