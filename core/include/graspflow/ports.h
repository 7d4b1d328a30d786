// Port handles and the port list of a node or mode rule.
//
// A node's ports are the members of one aggregate, declared once:
//
//   struct ScalePorts {
//     graspflow::Input<graspflow::Scalar> in{"in", "value to scale"};
//     graspflow::Output<graspflow::Scalar> out{"out", "scaled value"};
//   };
//   class ScaleNode final : public graspflow::Node, public graspflow::WithPorts<ScalePorts> {
//     ... ctx.get(kPorts.in) ... ctx.put(kPorts.out, ...)
//   };
//
// The framework enumerates the aggregate's members (no second list to keep in
// step), so a port cannot be declared and forgotten: every member is in the
// node's contract, and a member that is not a port handle does not compile.
#pragma once

#include <cstddef>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "graspflow/message.h"

namespace graspflow {

template <Message T>
struct Input {
  const char* name;
  const char* doc = "";
  bool required = true;
};

/// An input that may be absent for a frame (unconnected, or its producer did
/// not run because it sits in a mode branch that was not chosen).
template <Message T>
struct OptionalInput {
  const char* name;
  const char* doc = "";
};

template <Message T>
struct Output {
  const char* name;
  const char* doc = "";
};

struct PortSpec {
  const char* key = nullptr;  ///< identity of the handle (its name literal)
  std::string name;
  std::string type;  ///< MessageTraits<T>::kName
  std::string doc;
  bool required = true;
};

/// The PortSpec of a typed port handle.
template <Message T>
PortSpec port_spec(const Input<T>& p) {
  return {p.name, p.name, MessageTraits<T>::kName, p.doc, p.required};
}
template <Message T>
PortSpec port_spec(const OptionalInput<T>& p) {
  return {p.name, p.name, MessageTraits<T>::kName, p.doc, false};
}
template <Message T>
PortSpec port_spec(const Output<T>& p) {
  return {p.name, p.name, MessageTraits<T>::kName, p.doc, true};
}

template <class T>
struct IsInputPort : std::false_type {};
template <Message T>
struct IsInputPort<Input<T>> : std::true_type {};
template <Message T>
struct IsInputPort<OptionalInput<T>> : std::true_type {};
template <class T>
struct IsOutputPort : std::false_type {};
template <Message T>
struct IsOutputPort<Output<T>> : std::true_type {};

template <class T>
concept PortHandle = IsInputPort<T>::value || IsOutputPort<T>::value;

/// Gives a class its port aggregate `kPorts` (and `Ports`, its type).
template <class P>
struct WithPorts {
  static_assert(std::is_aggregate_v<P>, "a Ports struct is an aggregate of port handles");
  using Ports = P;
  static constexpr P kPorts{};
};

/// No ports (sources of nothing, sinks that only log the frame record).
struct NoPorts {};

namespace detail {

/// Converts to anything: probes how many members an aggregate has.
struct AnyMember {
  template <class U>
  operator U() const;  // declared only: used in unevaluated contexts
};

template <class T, class... A>
consteval std::size_t member_count() {
  if constexpr (requires { T{A{}..., AnyMember{}}; })
    return member_count<T, A..., AnyMember>();
  else
    return sizeof...(A);
}

/// Calls f(member) for each member of the aggregate `p`, in declaration order.
template <class P, class F>
void for_each_member(const P& p, F&& f) {
  constexpr std::size_t n = member_count<P>();
  static_assert(n <= 8, "a Ports struct has at most 8 ports; group messages if you need more");
  // clang-format off
  if constexpr (n == 0) { (void)p; (void)f; }
  else if constexpr (n == 1) { const auto& [a] = p; f(a); }
  else if constexpr (n == 2) { const auto& [a, b] = p; f(a); f(b); }
  else if constexpr (n == 3) { const auto& [a, b, c] = p; f(a); f(b); f(c); }
  else if constexpr (n == 4) { const auto& [a, b, c, d] = p; f(a); f(b); f(c); f(d); }
  else if constexpr (n == 5) { const auto& [a, b, c, d, e] = p; f(a); f(b); f(c); f(d); f(e); }
  else if constexpr (n == 6) {
    const auto& [a, b, c, d, e, g] = p; f(a); f(b); f(c); f(d); f(e); f(g); }
  else if constexpr (n == 7) {
    const auto& [a, b, c, d, e, g, h] = p; f(a); f(b); f(c); f(d); f(e); f(g); f(h); }
  else if constexpr (n == 8) {
    const auto& [a, b, c, d, e, g, h, i] = p; f(a); f(b); f(c); f(d); f(e); f(g); f(h); f(i); }
  // clang-format on
}

/// The port specs of an aggregate of port handles, inputs and outputs apart.
struct PortLists {
  std::vector<PortSpec> inputs;
  std::vector<PortSpec> outputs;
};

template <class P>
PortLists port_lists() {
  PortLists out;
  for_each_member(P{}, [&](const auto& port) {
    using Handle = std::remove_cvref_t<decltype(port)>;
    static_assert(PortHandle<Handle>,
                  "every member of a Ports struct must be an Input, OptionalInput or Output");
    if constexpr (IsInputPort<Handle>::value) out.inputs.push_back(port_spec(port));
    else out.outputs.push_back(port_spec(port));
  });
  return out;
}

/// Problems with a port list (empty or repeated names); empty when sound.
std::vector<std::string> check_ports(const PortLists& ports);

}  // namespace detail
}  // namespace graspflow
