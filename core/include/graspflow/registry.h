// Registries of node types and mode rules, filled by static registrars
// (GRASPFLOW_REGISTER_NODE / GRASPFLOW_REGISTER_MODE) in the core, in the
// built-in node library and in plug-ins loaded with `plugins:`.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "graspflow/node.h"

namespace graspflow {

class ModeRule;

/// Type-erased access to one parameter struct.
struct ParamAccess {
  std::function<void(ParamVisitor&)> visit_defaults;  ///< visits a default instance
};

/// Makes a node from parameters already read and checked: a loaded graph
/// keeps one per node and builds fresh nodes (fresh state) for every run.
using NodeFactory = std::function<std::unique_ptr<Node>()>;

struct NodeType {
  NodeSpec spec;
  ParamAccess params;
  /// Applies `apply` to a default Params and returns the factory that
  /// constructs the node from them; empty when `apply` reported errors.
  std::function<NodeFactory(ParamVisitor& apply, const std::function<bool()>& ok)> create;
  std::string origin;  ///< "builtin" or the plug-in path
  /// Problems found in the contract at registration (repeated or empty port
  /// names); a type with any cannot be built, and `graspflow nodes` shows them.
  std::vector<std::string> contract_errors;
  /// Readers only: does this source read `path`? (used by --input)
  std::function<bool(const std::string&)> accepts_input;
};

/// A mode rule's contract: name, doc; the registry adds the gate inputs it
/// reads (the inputs of its Ports struct) and the evidence it hands to the
/// chosen branch (its outputs).
class ModeSpec {
 public:
  ModeSpec(std::string name, std::string doc) : name_(std::move(name)), doc_(std::move(doc)) {}
  ModeSpec& add_input(PortSpec p) {
    inputs_.push_back(std::move(p));
    return *this;
  }
  ModeSpec& add_output(PortSpec p) {
    outputs_.push_back(std::move(p));
    return *this;
  }
  const std::string& name() const { return name_; }
  const std::string& doc() const { return doc_; }
  const std::vector<PortSpec>& inputs() const { return inputs_; }
  const std::vector<PortSpec>& outputs() const { return outputs_; }

 private:
  std::string name_;
  std::string doc_;
  std::vector<PortSpec> inputs_;
  std::vector<PortSpec> outputs_;
};

struct ModeType {
  ModeSpec spec;
  ParamAccess params;
  std::function<std::unique_ptr<ModeRule>(ParamVisitor& apply, const std::function<bool()>& ok)>
      create;
  std::string origin;
  std::vector<std::string> contract_errors;  ///< as NodeType::contract_errors
};

/// Process-wide registry. Registration happens at static-initialisation time
/// of the library that defines the type; lookups happen while building graphs.
class Registry {
 public:
  static Registry& instance();

  void add_node(NodeType type);
  void add_mode(ModeType type);
  const NodeType* node(const std::string& name) const;
  const ModeType* mode(const std::string& name) const;
  std::vector<std::string> node_names() const;
  std::vector<std::string> mode_names() const;
  /// Origin stamped on types registered from now on (set by the plug-in loader).
  void set_origin(std::string origin);

 private:
  mutable std::mutex mutex_;
  std::map<std::string, NodeType> nodes_;
  std::map<std::string, ModeType> modes_;
  std::string origin_ = "builtin";
};

namespace detail {

/// check_ports, and: a node that declares state is serial.
std::vector<std::string> check_contract(const NodeSpec& spec, const PortLists& ports);

template <class N>
concept RegistrableNode = std::is_base_of_v<Node, N> && ParamStruct<typename N::Params> &&
    std::is_aggregate_v<typename N::Ports> &&
    std::is_constructible_v<N, const typename N::Params&> && requires {
      { N::spec() } -> std::same_as<NodeSpec>;
    };

template <class N>
NodeType make_node_type() {
  using P = typename N::Params;
  NodeSpec spec = N::spec();
  const PortLists ports = port_lists<typename N::Ports>();
  for (const PortSpec& p : ports.inputs) spec.add_input(p);
  for (const PortSpec& p : ports.outputs) spec.add_output(p);
  if constexpr (std::is_base_of_v<SourceNode, N>) spec.kind(NodeKind::kSource);
  if constexpr (std::is_base_of_v<SinkNode, N>) spec.kind(NodeKind::kSink);
  const NodeSpec spec_copy = spec;
  return NodeType{
      std::move(spec),
      ParamAccess{[](ParamVisitor& v) {
        P p;
        p.visit(v);
      }},
      [](ParamVisitor& apply, const std::function<bool()>& ok) -> NodeFactory {
        auto p = std::make_shared<P>();
        p->visit(apply);
        if (!ok()) return {};
        return [p]() -> std::unique_ptr<Node> { return std::make_unique<N>(*p); };
      },
      {},
      check_contract(spec_copy, ports),
      {}};
}

template <class N>
NodeType make_node_type_with_reader() {
  NodeType t = make_node_type<N>();
  if constexpr (requires(const std::string& p) {
                  { N::accepts_input(p) } -> std::convertible_to<bool>;
                })
    t.accepts_input = [](const std::string& p) { return N::accepts_input(p); };
  return t;
}

struct NodeRegistrar {
  explicit NodeRegistrar(NodeType type) { Registry::instance().add_node(std::move(type)); }
};
struct ModeRegistrar {
  explicit ModeRegistrar(ModeType type) { Registry::instance().add_mode(std::move(type)); }
};

}  // namespace detail
}  // namespace graspflow

#define GRASPFLOW_CONCAT_INNER(a, b) a##b
#define GRASPFLOW_CONCAT(a, b) GRASPFLOW_CONCAT_INNER(a, b)

/// Registers a node class. Put it right after the class, in its .cc file.
#define GRASPFLOW_REGISTER_NODE(CLASS)                                                   \
  static_assert(::graspflow::detail::RegistrableNode<CLASS>,                             \
                #CLASS " must derive from graspflow::Node, have a Ports struct (derive " \
                       "from graspflow::WithPorts<P>), a Params struct with "            \
                       "visit(ParamVisitor&), a constructor from const Params& and "     \
                       "static NodeSpec spec()");                                        \
  static const ::graspflow::detail::NodeRegistrar GRASPFLOW_CONCAT(graspflow_node_reg_, \
                                                                   __LINE__){           \
      ::graspflow::detail::make_node_type_with_reader<CLASS>()}
