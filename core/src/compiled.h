// The validated graph: runtime nodes, edges, slots and activation tables.
#pragma once

#include <algorithm>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "graspflow/mode.h"
#include "internal.h"
#include "mode_switch.h"

namespace graspflow::detail {

/// The built-in mode gate, a switch container: it scores every mode's rule,
/// routes the frame to the chosen branch with the rule's evidence, and the
/// branches' shared outputs are merged back (see CompiledGraph::merged).
class GateNode final : public Node, public WithPorts<NoPorts> {
 public:
  /// How the modes' rules decide (README, "The mode gate's policy") and how
  /// decisions switch over time (README, "Switching").
  struct Params {
    double min_confidence = 0.0;
    std::string policy = "fallback";
    std::vector<std::string> fallback;
    SwitchParams switching;  ///< every mode's, unless its entry's `switching:` says otherwise
    void visit(ParamVisitor& v) {
      v.field("min_confidence", min_confidence,
              "a mode is chosen only when its confidence reaches this", Limits::range(0.0, 1.0));
      v.field("policy", policy,
              "fallback: the modes listed in 'fallback' are consulted only when no other mode "
              "applies; confidence: every mode competes. Either way the applicable mode with the "
              "highest confidence wins",
              Limits::one_of({"fallback", "confidence"}));
      v.field("fallback", fallback,
              "modes consulted only when no other applies (policy fallback; the paper's "
              "pot-handle test runs only without a prominent plane)");
      switching.visit(v);
    }
  };
  /// One frame scored: the rules' confidences and the raw decision.
  struct Scores {
    int raw = -1;                               ///< -1: no mode applies
    std::vector<std::optional<double>> scores;  ///< per mode, in [0, 1]; nullopt: not applicable
    bool blind = false;  ///< no mode applies and no rule could judge the frame (ModeRule::judges)
    /// Per mode that applied: how near its evidence comes to the near limit
    /// (ModeRule::clearance); nullopt otherwise or when its rule does not say.
    std::vector<std::optional<Clearance>> clearance;
  };
  static NodeSpec spec();
  explicit GateNode(const Params& p);
  void process(Context&) override {}

  void add_mode(std::string name, std::unique_ptr<ModeRule> rule, SwitchParams switching) {
    is_fallback_.push_back(std::find(fallback_.begin(), fallback_.end(), name) != fallback_.end());
    names_.push_back(std::move(name));
    rules_.push_back(std::move(rule));
    bindings_.emplace_back();
    switching_.push_back(switching);
  }
  /// The names in `fallback` that are not modes of this gate.
  std::vector<std::string> unknown_fallbacks() const;
  /// What rule `mode` reads (gate input slots) and writes (its evidence slots).
  void bind_mode(std::size_t mode, PortBinding binding) { bindings_[mode] = std::move(binding); }
  /// Scores the rules on the frame (policy fallback: the fallback modes only
  /// when no other applies), picks the raw decision and, when there is none,
  /// asks every rule whether it could judge the frame at all.
  Scores score(FrameState& frame) const;
  /// Clears the evidence of every mode but `branch` (-1: all), so a branch
  /// only ever sees its own rule's.
  void keep_evidence_of(FrameState& frame, int branch) const;
  const std::vector<std::string>& names() const { return names_; }
  double min_confidence() const { return min_confidence_; }
  /// The gate's own switching settings (a mode's `switching:` starts from them).
  const SwitchParams& default_switching() const { return default_switching_; }
  /// Per mode: its switching settings.
  const std::vector<SwitchParams>& switching() const { return switching_; }
  /// Whether decisions depend on earlier frames (any switching setting is set).
  bool switches() const {
    return std::any_of(switching_.begin(), switching_.end(),
                       [](const SwitchParams& p) { return p.active(); });
  }

 private:
  /// The best applicable mode among those with is_fallback_ == fallbacks.
  int best_of(FrameState& frame, bool fallbacks, Scores& out) const;

  double min_confidence_;
  std::vector<std::string> fallback_;  ///< empty under policy confidence
  std::vector<char> is_fallback_;      ///< per mode
  std::vector<std::string> names_;
  std::vector<std::unique_ptr<ModeRule>> rules_;
  std::vector<PortBinding> bindings_;
  SwitchParams default_switching_;
  std::vector<SwitchParams> switching_;  ///< per mode
};

struct Edge {
  int pred = -1;
  int gate_port = -1;     ///< the gate choice that carries it when pred is the gate, else -1
  bool required = true;   ///< feeds a required input (or is a branch-membership edge)
};

struct InputRef {
  std::string port;
  int producer = -1;
};

struct RtNode {
  std::string id;
  std::string type;
  std::string branch;  ///< mode subgraph that holds the node
  SourceLocation where;
  bool valid = true;
  std::unique_ptr<NodeSpec> spec;
  NodeFactory factory;          ///< fresh instances (fresh state) for each run
  std::unique_ptr<Node> impl;   ///< the current run's instance
  PortBinding binding;
  /// Every parameter as the node runs with it: name, YAML text (the graph's or
  /// an override's value, else the default). Recorded with outputs.
  std::vector<std::pair<std::string, std::string>> resolved_params;
  std::vector<Edge> preds;  ///< distinct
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
  /// Outputs the mode branches share (a `gate/objects` reference): per port
  /// name, the (node, slot) of each branch's producer; exactly one writes.
  std::map<std::string, std::vector<std::pair<int, int>>> merged;
  /// Per gate output: the choice whose frames carry it (decisions, evidence).
  std::vector<int> gate_output_choice;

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
/// What FrameValues reads: the compiled graph and one finished frame.
struct FrameValues::Impl {
  const detail::CompiledGraph& g;
  const detail::FrameState& frame;
};

struct Graph::Impl {
  detail::CompiledGraph g;
  int runs = 0;  ///< the instances built at load serve the first run
};
}  // namespace graspflow
