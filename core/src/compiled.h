// The validated graph: runtime nodes, edges, slots and activation tables.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "graspflow/mode.h"
#include "internal.h"

namespace graspflow::detail {

/// The built-in mode gate; the executor drives it through `choose`.
class GateNode final : public Node {
 public:
  struct Params {
    double min_confidence = 0.0;
    void visit(ParamVisitor& v) {
      v.field("min_confidence", min_confidence,
              "a mode is chosen only when its confidence reaches this", Limits::range(0.0, 1.0));
    }
  };
  static NodeSpec spec();
  explicit GateNode(const Params& p);
  void process(Context&) override {}

  void add_mode(std::string name, std::unique_ptr<ModeRule> rule) {
    names_.push_back(std::move(name));
    rules_.push_back(std::move(rule));
  }
  /// Index of the chosen mode, or -1 for none.
  int choose(const Context& ctx, double& confidence) const;
  const std::vector<std::string>& names() const { return names_; }

 private:
  double min_confidence_;
  std::vector<std::string> names_;
  std::vector<std::unique_ptr<ModeRule>> rules_;
};

struct Edge {
  int pred = -1;
  int gate_port = -1;     ///< output index when pred is the gate, else -1
  bool required = true;   ///< feeds a required input (or is a branch-membership edge)
};

struct InputRef {
  std::string port;
  int producer = -1;
  int gate_port = -1;
};

struct RtNode {
  std::string id;
  std::string type;
  std::string branch;  ///< mode subgraph that holds the node
  SourceLocation where;
  bool valid = true;
  std::unique_ptr<NodeSpec> spec;
  std::unique_ptr<Node> impl;
  PortBinding binding;
  std::vector<Edge> preds;  ///< distinct
  std::vector<int> succ;
  std::vector<InputRef> input_refs;
  bool gated = false;             ///< downstream of the gate
  int static_pending = 0;         ///< arrivals from preds not downstream of the gate
  std::vector<int> dyn_pending;   ///< per gate choice: arrivals from gated preds
  std::vector<char> active;       ///< per gate choice

  NodeKind kind() const { return spec->kind(); }
};

struct CompiledGraph {
  std::string name;
  ExecutionSettings execution;
  std::vector<RtNode> nodes;
  std::map<std::string, int> index;
  std::map<std::pair<std::string, std::string>, std::pair<std::string, std::string>>
      aliases;  ///< module outputs: (instance, output) -> (node, port)
  std::vector<int> topo;
  std::vector<int> sinks;
  std::vector<int> gated_nodes;
  int source = -1;
  int gate = -1;
  int num_slots = 0;
  int choices = 1;                ///< modes + none (1 without a gate)
  std::vector<int> active_count;  ///< per choice: gated nodes that run
  int base_outstanding = 0;

  const GateNode* gate_node() const {
    return gate < 0 ? nullptr : static_cast<const GateNode*>(nodes[gate].impl.get());
  }
  int num_modes() const { return gate_node() ? static_cast<int>(gate_node()->names().size()) : 0; }
  std::string choice_name(int c) const {
    return c < num_modes() ? gate_node()->names()[c] : "none";
  }
};

void build_graph(const GraphDecl& decl, std::vector<Diagnostic>& diags, CompiledGraph& out);

}  // namespace graspflow::detail

namespace graspflow {
struct Graph::Impl {
  detail::CompiledGraph g;
  bool ran = false;
};
}  // namespace graspflow
