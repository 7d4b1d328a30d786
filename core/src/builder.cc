// Declarations -> a validated, executable graph (nodes, ports, activation).
#include <algorithm>
#include <functional>
#include <set>

#include <fmt/format.h>

#include "compiled.h"
#include "graspflow/mode.h"
#include "graspflow/registry.h"

namespace graspflow::detail {

// ---------------------------------------------------------------- the gate

GateNode::GateNode(const Params& p)
    : min_confidence_(p.min_confidence),
      fallback_(p.policy == "confidence" ? std::vector<std::string>{} : p.fallback),
      default_switching_(p.switching) {}

std::vector<std::string> GateNode::unknown_fallbacks() const {
  std::vector<std::string> out;
  for (const std::string& f : fallback_)
    if (std::find(names_.begin(), names_.end(), f) == names_.end()) out.push_back(f);
  return out;
}

NodeSpec GateNode::spec() {
  return NodeSpec("mode_gate",
                  "Routes each frame to exactly one mode branch (or 'none'): consults every "
                  "mode's scoring rule and picks the applicable one with the highest confidence. "
                  "Inputs are the union of its rules' inputs; one GateDecision output per mode, "
                  "plus 'none'.")
      .kind(NodeKind::kGate)
      .concurrency(Concurrency::kUnlimited)
      .example(R"(- id: gate
  type: mode_gate
  inputs: {value: source/value}
  modes:
    low:  {rule: scalar_band, params: {max: 0.0}}
    high: {rule: scalar_band, params: {min: 0.0}})");
}

/// Outputs of a gate: one decision per mode, "none", then each rule's evidence
/// as "<mode>.<port>".
std::string evidence_port(const std::string& mode, const std::string& port) {
  return mode + "." + port;
}

int GateNode::best_of(FrameState& frame, bool fallbacks, Scores& out) const {
  std::vector<std::optional<double>>& scores = out.scores;
  const bool follow = switches();  // only a switching policy follows the clearance
  int best = -1;
  for (std::size_t i = 0; i < rules_.size(); ++i) {
    if ((is_fallback_[i] != 0) != fallbacks) continue;
    Context ctx(frame, bindings_[i]);
    const std::optional<double> score = rules_[i]->score(ctx);
    if (!score) continue;
    const double s = std::clamp(*score, 0.0, 1.0);
    scores[i] = s;
    if (follow) out.clearance[i] = rules_[i]->clearance(ctx);
    if (s < min_confidence_) continue;
    if (best < 0 || s > *scores[best]) best = static_cast<int>(i);
  }
  return best;
}

GateNode::Scores GateNode::score(FrameState& frame) const {
  // Policy fallback: the fallback modes only when no other applies. Policy
  // confidence: no mode is a fallback, all compete in the first round.
  Scores out;
  out.scores.resize(rules_.size());
  out.clearance.resize(rules_.size());
  out.raw = best_of(frame, false, out);
  if (out.raw < 0) out.raw = best_of(frame, true, out);
  if (out.raw < 0) {
    out.blind = true;
    for (std::size_t i = 0; i < rules_.size() && out.blind; ++i) {
      Context ctx(frame, bindings_[i]);
      out.blind = !rules_[i]->judges(ctx);
    }
  }
  return out;
}

void GateNode::keep_evidence_of(FrameState& frame, int branch) const {
  for (std::size_t i = 0; i < rules_.size(); ++i) {
    if (static_cast<int>(i) == branch) continue;
    for (const BoundPort& out : bindings_[i].outputs) frame.slots[out.slot].reset();
  }
}

GRASPFLOW_REGISTER_NODE(GateNode);

// ---------------------------------------------------------------- builder

namespace {

class Builder {
 public:
  Builder(const GraphDecl& decl, std::vector<Diagnostic>& diags, CompiledGraph& out)
      : decl_(decl), diags_(diags), g_(out) {}

  void build() {
    g_.name = decl_.name.empty() ? decl_.file : decl_.name;
    g_.execution = decl_.execution;
    for (const auto& [key, ref] : decl_.aliases) g_.aliases[key] = {ref.node, ref.port};
    create_nodes();
    index_and_slots();
    check_roles();
    find_merged_outputs();
    bind_inputs();
    bind_mode_rules();
    check_module_inputs();
    add_branch_edges();
    if (!diags_.empty()) return;  // the analyses below assume a well-formed graph
    if (!topological_order()) return;
    analyse_activation();
  }

 private:
  void error(const SourceLocation& where, const std::string& node, const std::string& msg) {
    diags_.push_back({where, node, msg});
  }

  void create_nodes() {
    for (const NodeDecl& d : decl_.nodes) {
      const NodeType* type = Registry::instance().node(d.type);
      if (type == nullptr) {
        std::string msg = "unknown node type '" + d.type + "'";
        const std::string guess = did_you_mean(d.type, Registry::instance().node_names());
        if (!guess.empty()) msg += " (did you mean '" + guess + "'?)";
        error(d.type_where, d.id, msg + "; `graspflow nodes` lists the registered types");
        g_.nodes.emplace_back();  // keep indices aligned with declarations
        g_.nodes.back().id = d.id;
        g_.nodes.back().valid = false;
        continue;
      }
      if (!type->contract_errors.empty()) {
        error(d.type_where, d.id,
              "node type '" + d.type + "' has a broken contract: " + join(type->contract_errors, "; "));
        g_.nodes.emplace_back();
        g_.nodes.back().id = d.id;
        g_.nodes.back().valid = false;
        continue;
      }
      RtNode n;
      n.id = d.id;
      n.type = d.type;
      n.branch = d.branch;
      n.where = d.where;
      n.spec = std::make_unique<NodeSpec>(type->spec);
      YamlParamReader reader(d.params, d.id, diags_);
      try {
        n.factory = create_from(*type, reader);
        if (n.factory) n.impl = n.factory();
      } catch (const std::exception& e) {
        error(d.where, d.id, std::string("cannot construct: ") + e.what());
      }
      ParamDocCollector defaults;
      type->params.visit_defaults(defaults);
      for (const ParamDoc& doc : defaults.docs) {
        const auto given = d.params.find(doc.name);
        if (given == d.params.end()) {
          n.resolved_params.emplace_back(doc.name, doc.default_value);
        } else {
          YAML::Emitter text;
          text << YAML::Flow << given->second.node;
          n.resolved_params.emplace_back(doc.name, text.c_str());
        }
      }
      if (!n.impl) n.valid = false;
      // A second gate is an error (check_roles says so); its modes are
      // not built: the gate tables (rule_specs_, gate_output_choice) are the
      // first gate's, and a second gate's modes indexed them past its own.
      if (n.spec->kind() == NodeKind::kGate && n.impl) {
        if (gate_built_) {
          n.valid = false;  // its wiring is not checked either: nothing but that error
        } else {
          build_gate(d, n);
          gate_built_ = true;
        }
      }
      g_.nodes.push_back(std::move(n));
    }
  }

  void build_gate(const NodeDecl& d, RtNode& n) {
    auto* gate = static_cast<GateNode*>(n.impl.get());
    // The gate's inputs: the union of its rules' inputs, required when any rule requires it.
    std::vector<PortSpec> inputs;
    std::vector<PortSpec> outputs;
    for (const ModeDecl& m : d.modes) {
      const ModeType* type = Registry::instance().mode(m.rule);
      if (type == nullptr) {
        std::string msg = fmt::format("mode '{}': unknown mode rule '{}'", m.name, m.rule);
        const std::string guess = did_you_mean(m.rule, Registry::instance().mode_names());
        if (!guess.empty()) msg += " (did you mean '" + guess + "'?)";
        error(m.where, d.id, msg + "; registered rules: " + join(Registry::instance().mode_names()));
        n.valid = false;
        continue;
      }
      if (!type->contract_errors.empty()) {
        error(m.where, d.id,
              fmt::format("mode '{}': rule '{}' has a broken contract: {}", m.name, m.rule,
                          join(type->contract_errors, "; ")));
        n.valid = false;
        continue;
      }
      YamlParamReader reader(m.params, d.id + " mode " + m.name, diags_);
      std::unique_ptr<ModeRule> rule;
      try {
        rule = create_from(*type, reader);
      } catch (const std::exception& e) {
        error(m.where, d.id, "mode '" + m.name + "': cannot construct rule: " + e.what());
      }
      if (!rule) {
        n.valid = false;
        continue;
      }
      for (const PortSpec& p : type->spec.inputs()) {
        auto known = std::find_if(inputs.begin(), inputs.end(),
                                  [&](const PortSpec& q) { return q.name == p.name; });
        if (known == inputs.end()) {
          inputs.push_back(p);
        } else if (known->type != p.type) {
          error(m.where, d.id,
                fmt::format("mode '{}' reads gate input '{}' as {}, another mode as {}", m.name,
                            p.name, p.type, known->type));
          n.valid = false;
        } else {
          known->required = known->required || p.required;
        }
      }
      SwitchParams switching = gate->default_switching();
      if (!m.switching.empty()) {
        YamlParamReader sw(m.switching, d.id + " mode " + m.name + " switching", diags_);
        switching.visit(sw);
        sw.finish();
        if (!sw.ok()) {
          n.valid = false;
          continue;
        }
      }
      gate->add_mode(m.name, std::move(rule), switching);
      outputs.push_back(PortSpec{nullptr, m.name, MessageTraits<GateDecision>::kName,
                                 "the decision, when the gate chose " + m.name, true});
      g_.gate_output_choice.push_back(static_cast<int>(rule_specs_.size()));
      rule_specs_.push_back(&type->spec);
    }
    if (n.valid) {
      for (const std::string& f : gate->unknown_fallbacks())
        error(d.where, d.id,
              fmt::format("params.fallback names '{}', which is not one of this gate's modes ({})",
                          f, join(gate->names())));
    }
    outputs.push_back(PortSpec{nullptr, "none", MessageTraits<GateDecision>::kName,
                               "the decision, when no mode applies", true});
    g_.gate_output_choice.push_back(static_cast<int>(rule_specs_.size()));
    for (std::size_t m = 0; m < rule_specs_.size(); ++m) {
      for (const PortSpec& p : rule_specs_[m]->outputs()) {
        PortSpec e = p;
        e.key = nullptr;
        e.name = evidence_port(gate->names()[m], p.name);
        e.doc = "evidence of mode " + gate->names()[m] + ": " + p.doc;
        outputs.push_back(std::move(e));
        g_.gate_output_choice.push_back(static_cast<int>(m));
      }
    }
    for (auto& p : inputs) n.spec->add_input(std::move(p));
    for (auto& p : outputs) n.spec->add_output(std::move(p));
  }

  // What each rule reads (the gate's inputs of the same names) and writes
  // (its evidence outputs on the gate).
  void bind_mode_rules() {
    if (g_.gate < 0 || !g_.nodes[g_.gate].impl) return;
    RtNode& gate_node = g_.nodes[g_.gate];
    auto* gate = static_cast<GateNode*>(gate_node.impl.get());
    for (std::size_t m = 0; m < rule_specs_.size() && m < gate->names().size(); ++m) {
      PortBinding b;
      for (const PortSpec& p : rule_specs_[m]->inputs()) {
        BoundPort bp{p.key, p.name, -1, {}};
        for (const BoundPort& in : gate_node.binding.inputs)
          if (in.name == p.name) bp = BoundPort{p.key, p.name, in.slot, in.merged};
        b.inputs.push_back(std::move(bp));
      }
      for (const PortSpec& p : rule_specs_[m]->outputs()) {
        const std::string name = evidence_port(gate->names()[m], p.name);
        for (const BoundPort& out : gate_node.binding.outputs)
          if (out.name == name) b.outputs.push_back(BoundPort{p.key, p.name, out.slot, {}});
      }
      gate->bind_mode(m, std::move(b));
    }
  }

  // Outputs that mode subgraphs export under the same name are one output of
  // the gate (the switch container's merge): `gate/objects` reads whichever
  // branch ran.
  void find_merged_outputs() {
    if (g_.gate < 0 || !g_.nodes[g_.gate].impl) return;
    const auto* gate = static_cast<const GateNode*>(g_.nodes[g_.gate].impl.get());
    const RtNode& gate_node = g_.nodes[g_.gate];
    for (const std::string& mode : gate->names()) {
      for (const auto& [key, target] : g_.aliases) {
        if (key.first != mode) continue;
        const PortRef at = follow_aliases(g_.aliases, target);
        auto it = g_.index.find(at.first);
        if (it == g_.index.end()) continue;  // reported where the alias is used
        const RtNode& producer = g_.nodes[it->second];
        if (!producer.spec) continue;
        for (std::size_t k = 0; k < producer.binding.outputs.size(); ++k) {
          if (producer.binding.outputs[k].name != at.second) continue;
          const std::string& type = producer.spec->outputs()[k].type;
          if (find_port(gate_node.spec->outputs(), key.second) != nullptr) {
            error(gate_node.where, gate_node.id,
                  fmt::format("mode '{}' exports '{}', which is also a gate output name", mode,
                              key.second));
            continue;
          }
          auto known = merged_types_.find(key.second);
          if (known != merged_types_.end() && known->second != type) {
            error(gate_node.where, gate_node.id,
                  fmt::format("mode '{}' exports '{}' as {}, another mode as {}", mode,
                              key.second, type, known->second));
            continue;
          }
          merged_types_[key.second] = type;
          g_.merged[key.second].emplace_back(it->second, producer.binding.outputs[k].slot);
        }
      }
    }
  }

  void index_and_slots() {
    for (std::size_t i = 0; i < g_.nodes.size(); ++i) {
      RtNode& n = g_.nodes[i];
      g_.index[n.id] = static_cast<int>(i);
      if (!n.valid && !n.spec) continue;
      for (const PortSpec& p : n.spec->outputs())
        n.binding.outputs.push_back({p.key, p.name, g_.num_slots++, {}});
      for (const PortSpec& p : n.spec->inputs()) n.binding.inputs.push_back({p.key, p.name, -1, {}});
    }
  }

  std::vector<std::string> ids() const {
    std::vector<std::string> out;
    for (const auto& n : g_.nodes) out.push_back(n.id);
    return out;
  }

  static std::vector<std::string> port_names(const std::vector<PortSpec>& ports) {
    std::vector<std::string> out;
    for (const auto& p : ports) out.push_back(p.name + " (" + p.type + ")");
    return out;
  }

  static const PortSpec* find_port(const std::vector<PortSpec>& ports, const std::string& name) {
    for (const auto& p : ports)
      if (p.name == name) return &p;
    return nullptr;
  }

  // Checks that `ref` names an existing output; returns its node index or -1.
  int resolve_output(const Ref& ref, const std::string& consumer, const PortSpec** port) {
    auto it = g_.index.find(ref.node);
    if (it == g_.index.end()) {
      std::string msg = fmt::format("'{}' refers to unknown node '{}'", ref.text, ref.node);
      const std::string guess = did_you_mean(ref.node, ids());
      if (!guess.empty()) msg += " (did you mean '" + guess + "'?)";
      error(ref.where, consumer, msg);
      return -1;
    }
    const RtNode& producer = g_.nodes[it->second];
    if (!producer.spec) return -1;  // unknown type, reported already
    *port = find_port(producer.spec->outputs(), ref.port);
    if (*port == nullptr) {
      std::vector<std::string> names;
      for (const auto& p : producer.spec->outputs()) names.push_back(p.name);
      std::string msg =
          fmt::format("node '{}' ({}) has no output '{}'", ref.node, producer.type, ref.port);
      const std::string guess = did_you_mean(ref.port, names);
      if (!guess.empty()) msg += " (did you mean '" + guess + "'?)";
      msg += "; outputs: " + (names.empty() ? std::string("(none)") : join(names));
      error(ref.where, consumer, msg);
      return -1;
    }
    return it->second;
  }

  void add_edge(int node, int pred, int gate_port, bool required) {
    for (Edge& e : g_.nodes[node].preds) {
      if (e.pred == pred && e.gate_port == gate_port) {
        e.required |= required;
        return;
      }
    }
    g_.nodes[node].preds.push_back(Edge{pred, gate_port, required});
  }

  void bind_inputs() {
    for (std::size_t i = 0; i < decl_.nodes.size(); ++i) {
      const NodeDecl& d = decl_.nodes[i];
      RtNode& n = g_.nodes[i];
      if (!n.spec) continue;
      std::set<std::string> connected;
      for (const auto& [port_name, ref] : d.inputs) {
        if (ref.poisoned) {  // bound to an unbound module input, reported already
          connected.insert(port_name);
          continue;
        }
        const PortSpec* in = find_port(n.spec->inputs(), port_name);
        if (ref.absent && in != nullptr) {  // an optional module input nobody bound
          if (in->required)
            error(d.where, d.id,
                  fmt::format("required input '{}' reads {}, an optional input of its subgraph "
                              "that is not bound",
                              port_name, ref.text));
          connected.insert(port_name);
          continue;
        }
        // A gate whose mode rules failed to build has incomplete ports: don't cascade.
        if (in == nullptr && n.spec->kind() == NodeKind::kGate && !n.valid) continue;
        if (in == nullptr) {
          std::vector<std::string> names;
          for (const auto& p : n.spec->inputs()) names.push_back(p.name);
          std::string msg = fmt::format("node type '{}' has no input '{}'", n.type, port_name);
          const std::string guess = did_you_mean(port_name, names);
          if (!guess.empty()) msg += " (did you mean '" + guess + "'?)";
          msg += "; inputs: " + (names.empty() ? std::string("(none)")
                                               : join(port_names(n.spec->inputs())));
          error(ref.where, n.id, msg);
          continue;
        }
        connected.insert(port_name);
        if (g_.gate >= 0 && ref.node == g_.nodes[g_.gate].id && g_.merged.count(ref.port)) {
          bind_merged(static_cast<int>(i), port_name, *in, ref);
          continue;
        }
        const PortSpec* out = nullptr;
        const int producer = resolve_output(ref, n.id, &out);
        if (producer < 0) continue;
        if (in->type != out->type && in->type != MessageTraits<Trigger>::kName) {
          error(ref.where, n.id,
                fmt::format("type mismatch: input '{}' takes {}, but '{}/{}' produces {}",
                            port_name, in->type, ref.node, ref.port, out->type));
          continue;
        }
        const RtNode& p = g_.nodes[producer];
        int slot = -1;
        int gate_port = -1;
        for (std::size_t k = 0; k < p.binding.outputs.size(); ++k) {
          if (p.binding.outputs[k].name == ref.port) {
            slot = p.binding.outputs[k].slot;
            if (p.spec->kind() == NodeKind::kGate) gate_port = g_.gate_output_choice[k];
          }
        }
        for (auto& b : n.binding.inputs)
          if (b.name == port_name) b.slot = slot;
        if (n.spec->kind() != NodeKind::kSink)
          add_edge(static_cast<int>(i), producer, gate_port, in->required);
        n.input_refs.push_back({port_name, producer});
      }
      for (const PortSpec& p : n.spec->inputs()) {
        if (p.required && !connected.count(p.name))
          error(d.where, n.id,
                fmt::format("required input '{}' ({}) is not connected", p.name, p.type));
      }
    }
  }

  // An input bound to a merged branch output: it reads the slot of whichever
  // branch ran, and waits for every branch producer that runs (none or one).
  void bind_merged(int i, const std::string& port_name, const PortSpec& in, const Ref& ref) {
    RtNode& n = g_.nodes[i];
    const std::string& type = merged_types_.at(ref.port);
    if (in.type != type && in.type != MessageTraits<Trigger>::kName) {
      error(ref.where, n.id,
            fmt::format("type mismatch: input '{}' takes {}, but '{}/{}' (merged from the mode "
                        "branches) is {}",
                        port_name, in.type, ref.node, ref.port, type));
      return;
    }
    if (in.required) {
      error(ref.where, n.id,
            fmt::format("input '{}' reads the merged branch output '{}/{}', which is absent on "
                        "frames no branch handles; make it an OptionalInput",
                        port_name, ref.node, ref.port));
      return;
    }
    std::vector<int> slots;
    for (const auto& [producer, slot] : g_.merged.at(ref.port)) {
      slots.push_back(slot);
      if (n.spec->kind() != NodeKind::kSink) add_edge(i, producer, -1, false);
      n.input_refs.push_back({port_name, producer});
    }
    for (auto& b : n.binding.inputs)
      if (b.name == port_name) b.merged = slots;
  }

  void check_module_inputs() {
    for (const ModuleInputCheck& m : decl_.module_inputs) {
      const PortSpec* out = nullptr;
      if (resolve_output(m.bound, m.module, &out) < 0) continue;
      if (out->type != m.type && m.type != MessageTraits<Trigger>::kName)
        error(m.bound.where, m.module,
              fmt::format("subgraph input '{}' is declared {}, but '{}/{}' produces {}", m.input,
                          m.type, m.bound.node, m.bound.port, out->type));
    }
  }

  void check_roles() {
    std::vector<int> sources, gates;
    for (std::size_t i = 0; i < g_.nodes.size(); ++i) {
      const RtNode& n = g_.nodes[i];
      if (!n.spec) continue;
      if (n.spec->kind() == NodeKind::kSource) sources.push_back(static_cast<int>(i));
      if (n.spec->kind() == NodeKind::kGate) gates.push_back(static_cast<int>(i));
      if (n.spec->kind() == NodeKind::kSink) g_.sinks.push_back(static_cast<int>(i));
    }
    const SourceLocation file_loc{decl_.file, 0, 0};
    if (sources.empty()) {
      error(file_loc, "", "the graph has no source node (exactly one is needed)");
    } else if (sources.size() > 1) {
      for (std::size_t k = 1; k < sources.size(); ++k)
        error(g_.nodes[sources[k]].where, g_.nodes[sources[k]].id,
              "a second source node; a graph has exactly one (first: '" +
                  g_.nodes[sources[0]].id + "')");
    } else {
      g_.source = sources[0];
    }
    if (gates.size() > 1) {
      for (std::size_t k = 1; k < gates.size(); ++k)
        error(g_.nodes[gates[k]].where, g_.nodes[gates[k]].id,
              "a second mode_gate; a graph has at most one (first: '" + g_.nodes[gates[0]].id +
                  "')");
    } else if (gates.size() == 1) {
      g_.gate = gates[0];
    }
  }

  // Every node of a mode's subgraph runs only when the gate picks that mode.
  void add_branch_edges() {
    for (std::size_t i = 0; i < g_.nodes.size(); ++i) {
      RtNode& n = g_.nodes[i];
      if (n.branch.empty() || g_.gate < 0 || !n.spec) continue;
      if (n.spec->kind() == NodeKind::kSink) {
        error(n.where, n.id, "sinks see every frame; put them outside mode subgraphs");
        continue;
      }
      const RtNode& gate = g_.nodes[g_.gate];
      for (std::size_t k = 0; k < gate.binding.outputs.size(); ++k)
        if (gate.binding.outputs[k].name == n.branch)
          add_edge(static_cast<int>(i), g_.gate, static_cast<int>(k), true);
    }
    // Nodes without inputs start from the source.
    for (std::size_t i = 0; i < g_.nodes.size(); ++i) {
      RtNode& n = g_.nodes[i];
      if (!n.spec || static_cast<int>(i) == g_.source) continue;
      if (n.spec->kind() == NodeKind::kSink) continue;
      if (n.preds.empty() && g_.source >= 0) add_edge(static_cast<int>(i), g_.source, -1, true);
    }
  }

  bool topological_order() {
    const int count = static_cast<int>(g_.nodes.size());
    std::vector<int> indegree(count, 0);
    std::vector<std::vector<int>> succ(count);
    for (int i = 0; i < count; ++i) {
      for (const Edge& e : g_.nodes[i].preds) {
        succ[e.pred].push_back(i);
        ++indegree[i];
      }
    }
    std::vector<int> ready;
    for (int i = 0; i < count; ++i)
      if (indegree[i] == 0) ready.push_back(i);
    while (!ready.empty()) {
      const int n = ready.back();
      ready.pop_back();
      g_.topo.push_back(n);
      for (int s : succ[n])
        if (--indegree[s] == 0) ready.push_back(s);
    }
    if (static_cast<int>(g_.topo.size()) == count) return true;
    // Report one cycle: walk predecessors among the unsorted nodes until one repeats.
    int at = -1;
    for (int i = 0; i < count; ++i)
      if (indegree[i] > 0) at = i;
    std::vector<int> path;
    std::vector<int> seen(count, -1);
    while (seen[at] < 0) {
      seen[at] = static_cast<int>(path.size());
      path.push_back(at);
      for (const Edge& e : g_.nodes[at].preds) {
        if (indegree[e.pred] > 0) {
          at = e.pred;
          break;
        }
      }
    }
    std::vector<std::string> names;
    for (std::size_t k = path.size(); k-- > static_cast<std::size_t>(seen[at]);)
      names.push_back(g_.nodes[path[k]].id);
    names.push_back(g_.nodes[path.back()].id);
    error(g_.nodes[at].where, g_.nodes[at].id, "cycle: " + join(names, " -> "));
    return false;
  }

  void analyse_activation() {
    const int count = static_cast<int>(g_.nodes.size());
    const int choices = g_.gate >= 0 ? g_.num_modes() + 1 : 1;
    g_.choices = choices;
    // Nodes downstream of the gate.
    for (int n : g_.topo) {
      for (const Edge& e : g_.nodes[n].preds)
        if (e.pred == g_.gate || g_.nodes[e.pred].gated) g_.nodes[n].gated = true;
    }
    g_.active_count.assign(choices, 0);
    for (int n = 0; n < count; ++n) {
      RtNode& node = g_.nodes[n];
      node.active.assign(choices, 1);
      node.dyn_pending.assign(choices, 0);
    }
    // A gated node runs for choice c when c is its home (its mode subgraph, or
    // any choice outside subgraphs) and every required input is produced.
    for (int c = 0; c < choices; ++c) {
      for (int n : g_.topo) {
        RtNode& node = g_.nodes[n];
        if (!node.gated) continue;
        bool active = node.branch.empty() || node.branch == g_.choice_name(c);
        int dyn = 0;
        for (const Edge& e : node.preds) {
          bool edge_active = true;
          if (e.pred == g_.gate) {
            edge_active = e.gate_port == c;
            dyn += edge_active;
          } else if (g_.nodes[e.pred].gated) {
            edge_active = g_.nodes[e.pred].active[c];
            dyn += edge_active;
          }
          if (e.required && !edge_active) active = false;
        }
        node.active[c] = active;
        node.dyn_pending[c] = active ? dyn : 0;
        if (active) ++g_.active_count[c];
      }
    }
    for (int n = 0; n < count; ++n) {
      RtNode& node = g_.nodes[n];
      for (const Edge& e : node.preds)
        if (!(e.pred == g_.gate || g_.nodes[e.pred].gated)) ++node.static_pending;
      if (n != g_.source && node.spec->kind() != NodeKind::kSink) {
        if (!node.gated) ++g_.base_outstanding;
        else g_.gated_nodes.push_back(n);
      }
    }
    if (g_.gate >= 0) ++g_.base_outstanding;  // placeholder the gate resolves
    check_gated_required_inputs();
  }

  // A gated node must run for at least one choice, else it is dead code.
  void check_gated_required_inputs() {
    for (const RtNode& n : g_.nodes) {
      if (!n.gated || n.spec->kind() == NodeKind::kSink) continue;
      if (std::find(n.active.begin(), n.active.end(), 1) != n.active.end()) continue;
      std::string why;
      for (const InputRef& in : n.input_refs) {
        const RtNode& p = g_.nodes[in.producer];
        if (!p.branch.empty() && p.branch != n.branch)
          why = fmt::format("input '{}' comes from '{}' (mode '{}')", in.port, p.id, p.branch);
      }
      error(n.where, n.id,
            fmt::format("node never runs: it {}, but {}; make that input optional or move the "
                        "node",
                        n.branch.empty() ? "is outside mode subgraphs"
                                         : "belongs to mode '" + n.branch + "'",
                        why.empty() ? "a required input is never produced" : why));
    }
  }

  const GraphDecl& decl_;
  std::vector<Diagnostic>& diags_;
  CompiledGraph& g_;
  std::vector<const ModeSpec*> rule_specs_;  ///< per mode of the (first) gate
  bool gate_built_ = false;
  std::map<std::string, std::string> merged_types_;
};

}  // namespace

void build_graph(const GraphDecl& decl, std::vector<Diagnostic>& diags, CompiledGraph& out) {
  Builder(decl, diags, out).build();
}

}  // namespace graspflow::detail
