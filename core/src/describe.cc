// Human-readable views: `graspflow nodes` and `graspflow dot`.
#include <fmt/format.h>

#include "compiled.h"
#include "graspflow/graph.h"
#include "graspflow/registry.h"

namespace graspflow {

namespace {
std::string describe_ports(const char* title, const std::vector<PortSpec>& ports) {
  if (ports.empty()) return fmt::format("  {}: (none)\n", title);
  std::string out = fmt::format("  {}:\n", title);
  for (const auto& p : ports)
    out += fmt::format("    {:<14} {:<14} {}{}\n", p.name, p.type,
                       p.required ? "" : "(optional) ", p.doc);
  return out;
}

std::string describe_params(const ParamAccess& access) {
  detail::ParamDocCollector docs;
  access.visit_defaults(docs);
  if (docs.docs.empty()) return "  params: (none)\n";
  std::string out = "  params:\n";
  for (const auto& d : docs.docs)
    out += fmt::format("    {:<18} {:<11} default {:<10} {}{}\n", d.name, d.type,
                       d.default_value, d.doc, d.limits.empty() ? "" : "  " + d.limits);
  return out;
}

const char* kind_name(NodeKind k) {
  switch (k) {
    case NodeKind::kSource: return "source";
    case NodeKind::kSink: return "sink";
    case NodeKind::kGate: return "gate";
    case NodeKind::kProcess: return "process";
  }
  return "?";
}
}  // namespace

std::string describe_node_types(const std::string& only) {
  const Registry& reg = Registry::instance();
  std::string out;
  bool found = false;
  for (const auto& name : reg.node_names()) {
    if (!only.empty() && name != only) continue;
    found = true;
    const NodeType* t = reg.node(name);
    // A reader: a source that `--input PATH` picks by the path.
    const bool reader = t->spec.kind() == NodeKind::kSource && t->accepts_input;
    out += fmt::format("{}  [{}, {}{}{}]\n  {}\n", name, kind_name(t->spec.kind()),
                       t->spec.concurrency() == Concurrency::kSerial ? "serial" : "unlimited",
                       reader ? ", reader" : "", t->origin == "builtin" ? "" : ", from " + t->origin,
                       t->spec.doc());
    if (t->spec.kind() == NodeKind::kGate) {
      out += "  inputs: the union of its modes' rule inputs\n"
             "  outputs: one GateDecision per mode, plus 'none'; each rule's evidence as\n"
             "    MODE.PORT; and every output the mode subgraphs share by name (merged:\n"
             "    it holds the output of whichever branch ran)\n";
    } else {
      out += describe_ports("inputs", t->spec.inputs());
      out += describe_ports("outputs", t->spec.outputs());
    }
    if (!t->spec.state_doc().empty()) out += "  state (per run): " + t->spec.state_doc() + "\n";
    for (const std::string& e : t->contract_errors) out += "  CONTRACT ERROR: " + e + "\n";
    out += describe_params(t->params);
    if (!t->spec.example_yaml().empty()) {
      out += "  example:\n";
      std::string ex = t->spec.example_yaml();
      std::size_t start = 0;
      while (start < ex.size()) {
        const auto end = ex.find('\n', start);
        out += "    " + ex.substr(start, end - start) + "\n";
        if (end == std::string::npos) break;
        start = end + 1;
      }
    }
    out += "\n";
  }
  for (const auto& name : reg.mode_names()) {
    if (!only.empty() && name != only) continue;
    found = true;
    const ModeType* t = reg.mode(name);
    out += fmt::format("{}  [mode rule{}]\n  {}\n", name,
                       t->origin == "builtin" ? "" : ", from " + t->origin, t->spec.doc());
    out += describe_ports("gate inputs", t->spec.inputs());
    out += describe_ports("evidence (to the chosen branch)", t->spec.outputs());
    for (const std::string& e : t->contract_errors) out += "  CONTRACT ERROR: " + e + "\n";
    out += describe_params(t->params);
    out += "\n";
  }
  if (!found) throw std::invalid_argument("no node type or mode rule named '" + only + "'");
  return out;
}

std::string Graph::dot() const {
  const detail::CompiledGraph& g = impl_->g;
  auto q = [](const std::string& s) { return "\"" + s + "\""; };
  std::string out = "digraph " + q(g.name) + " {\n  rankdir=LR;\n  node [shape=box, fontsize=10];\n";
  std::map<std::string, std::vector<int>> clusters;
  for (std::size_t i = 0; i < g.nodes.size(); ++i) clusters[g.nodes[i].branch].push_back(int(i));
  for (const auto& [branch, members] : clusters) {
    std::string indent = "  ";
    if (!branch.empty()) {
      out += "  subgraph " + q("cluster_" + branch) + " {\n    label=" + q("mode " + branch) +
             ";\n    style=rounded;\n";
      indent = "    ";
    }
    for (int i : members) {
      const auto& n = g.nodes[i];
      const char* shape = n.kind() == NodeKind::kGate     ? "diamond"
                          : n.kind() == NodeKind::kSource ? "invhouse"
                          : n.kind() == NodeKind::kSink   ? "house"
                                                          : "box";
      out += indent + q(n.id) + " [label=" + q(n.id + "\\n" + n.type) + ", shape=" + shape +
             "];\n";
    }
    if (!branch.empty()) out += "  }\n";
  }
  for (const auto& n : g.nodes) {
    for (const auto& in : n.input_refs) {
      const auto& p = g.nodes[in.producer];
      std::string port;
      for (const auto& b : n.binding.inputs)
        if (b.name == in.port) port = in.port;
      out += "  " + q(p.id) + " -> " + q(n.id) + " [label=" + q(port) + "];\n";
    }
    // Control edges from the gate to the nodes of a mode subgraph.
    for (const auto& e : n.preds) {
      if (e.pred != g.gate || e.gate_port < 0) continue;
      bool has_data_edge = false;
      for (const auto& in : n.input_refs) has_data_edge |= in.producer == g.gate;
      if (!has_data_edge)
        out += "  " + q(g.nodes[g.gate].id) + " -> " + q(n.id) + " [style=dashed, label=" +
               q(g.choice_name(e.gate_port)) + "];\n";
    }
  }
  return out + "}\n";
}

}  // namespace graspflow
