// The Graph API: load (file or string), validate, run, and FrameValues (the
// callback's view of a finished frame). Declarations -> graph: loader.cc and
// builder.cc; one run: executor.cc.
#include <spdlog/spdlog.h>

#include <filesystem>
#include <thread>

#include "compiled.h"
#include "executor.h"
#include "graspflow/graph.h"
#include "graspflow/registry.h"

namespace graspflow {

using detail::CompiledGraph;

const void* FrameValues::find(const std::string& ref, const char* type) const {
  const auto slash = ref.rfind('/');
  if (slash == std::string::npos)
    throw std::invalid_argument("FrameValues: '" + ref + "' is not 'node/port'");
  std::string node_id = ref.substr(0, slash);
  std::string port = ref.substr(slash + 1);
  // Module outputs ("tabletop/result") are aliases of inner ports; follow them.
  std::tie(node_id, port) = detail::follow_aliases(impl_.g.aliases, {node_id, port});
  auto it = impl_.g.index.find(node_id);
  if (it == impl_.g.index.end())
    throw std::invalid_argument("FrameValues: no node for '" + ref + "'");
  if (it->second == impl_.g.gate) {
    auto merged = impl_.g.merged.find(port);
    if (merged != impl_.g.merged.end()) {  // a branch output: whichever branch ran
      for (const auto& [producer, slot] : merged->second) {
        const detail::RtNode& p = impl_.g.nodes[producer];
        for (std::size_t k = 0; k < p.binding.outputs.size(); ++k)
          if (p.binding.outputs[k].slot == slot && p.spec->outputs()[k].type != type)
            throw std::invalid_argument("FrameValues: '" + ref + "' is " +
                                        p.spec->outputs()[k].type + ", not " + type);
        if (impl_.frame.slots[slot]) return impl_.frame.slots[slot].get();
      }
      return nullptr;
    }
  }
  const detail::RtNode& node = impl_.g.nodes[it->second];
  for (std::size_t k = 0; k < node.binding.outputs.size(); ++k) {
    if (node.binding.outputs[k].name != port) continue;
    if (node.spec->outputs()[k].type != type)
      throw std::invalid_argument("FrameValues: '" + ref + "' is " + node.spec->outputs()[k].type +
                                  ", not " + type);
    return impl_.frame.slots[node.binding.outputs[k].slot].get();
  }
  throw std::invalid_argument("FrameValues: node '" + node.id + "' has no output '" + port + "'");
}

namespace {

std::unique_ptr<Graph::Impl> build(const YAML::Node& root, const std::string& file,
                                   const LoadOptions& options, std::vector<Diagnostic>& diags) {
  detail::GraphDecl decl = detail::read_graph(root, file, options, diags);
  auto impl = std::make_unique<Graph::Impl>();
  if (diags.empty() || !decl.nodes.empty()) detail::build_graph(decl, diags, impl->g);
  return impl;
}

std::unique_ptr<Graph::Impl> load_file(const std::string& path, const LoadOptions& options,
                                       std::vector<Diagnostic>& diags) {
  if (!std::filesystem::exists(path)) {
    diags.push_back({SourceLocation{path, 0, 0}, "", "graph file not found"});
    return nullptr;
  }
  const std::optional<YAML::Node> root = detail::parse_yaml(path, diags);
  if (!root) return nullptr;
  return build(*root, path, options, diags);
}

}  // namespace

Graph::Graph(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Graph::Graph(Graph&&) noexcept = default;
Graph& Graph::operator=(Graph&&) noexcept = default;
Graph::~Graph() = default;

Graph Graph::load(const std::string& path, const LoadOptions& options) {
  std::vector<Diagnostic> diags;
  auto impl = load_file(path, options, diags);
  if (!diags.empty()) throw GraphError(std::move(diags));
  return Graph(std::move(impl));
}

Graph Graph::from_string(const std::string& yaml, const LoadOptions& options,
                         const std::string& base_dir) {
  std::vector<Diagnostic> diags;
  const std::string file = (std::filesystem::path(base_dir) / "<string>").string();
  const std::optional<YAML::Node> root = detail::parse_yaml(file, diags, "", &yaml);
  if (!root) throw GraphError(std::move(diags));
  auto impl = build(*root, file, options, diags);
  if (!diags.empty()) throw GraphError(std::move(diags));
  return Graph(std::move(impl));
}

std::vector<Diagnostic> Graph::validate(const std::string& path, const LoadOptions& options) {
  std::vector<Diagnostic> diags;
  load_file(path, options, diags);
  return diags;
}

RunReport Graph::run(const RunOptions& options) {
  // The run owns the nodes' state: every run after the first gets fresh
  // instances, built from the parameters validated at load (the gate holds
  // only immutable rules and is kept).
  if (impl_->runs++ > 0) {
    for (auto& n : impl_->g.nodes) {
      if (n.kind() == NodeKind::kGate) continue;
      try {
        n.impl = n.factory();
      } catch (const std::exception& e) {
        throw std::runtime_error("node '" + n.id + "' cannot be constructed for another run: " +
                                 e.what());
      }
    }
  }
  ExecutionSettings exec = options.execution.value_or(impl_->g.execution);
  return detail::execute(impl_->g, options, exec);
}

const ExecutionSettings& Graph::execution() const { return impl_->g.execution; }

bool Graph::source_paces_itself() const {
  const auto& g = impl_->g;
  if (g.source < 0 || static_cast<std::size_t>(g.source) >= g.nodes.size()) return false;
  const auto* source = dynamic_cast<const SourceNode*>(g.nodes[static_cast<std::size_t>(g.source)].impl.get());
  return source != nullptr && source->paces_itself();
}

std::vector<Graph::NodeParameters> Graph::parameters() const {
  std::vector<NodeParameters> out;
  for (const auto& n : impl_->g.nodes) out.push_back({n.id, n.type, n.resolved_params});
  return out;
}

std::vector<std::string> Graph::node_ids() const {
  std::vector<std::string> out;
  for (const auto& n : impl_->g.nodes) out.push_back(n.id);
  return out;
}

std::vector<std::string> Graph::modes() const {
  const auto* gate = impl_->g.gate_node();
  return gate ? gate->names() : std::vector<std::string>{};
}

}  // namespace graspflow
