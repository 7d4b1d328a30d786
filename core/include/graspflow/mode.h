// Modes are plug-ins: a mode is a name, a scoring rule the gate consults and
// an analyser subgraph. This header is the scoring-rule half; the graph file
// names the subgraph (see README, "Writing a plug-in mode").
//
//   struct BandPorts {
//     graspflow::Input<graspflow::Scalar> value{"value", "the gate's input of that name"};
//     graspflow::Output<graspflow::Scalar> excess{"excess", "evidence: how far inside the band"};
//   };
//   class BandMode final : public graspflow::ModeRule, public graspflow::WithPorts<BandPorts> {
//    public:
//     struct Params { double min = 0, max = 1; void visit(graspflow::ParamVisitor& v); };
//     static graspflow::ModeSpec spec() {
//       return graspflow::ModeSpec("band", "value inside [min, max)");
//     }
//     explicit BandMode(const Params& p) : p_(p) {}
//     std::optional<double> score(graspflow::Context& ctx) const override {
//       double v = ctx.get(kPorts.value).value;
//       if (v < p_.min || v >= p_.max) return std::nullopt;
//       ctx.put(kPorts.excess, graspflow::Scalar{v - p_.min});   // for the branch
//       return 1.0;
//     }
//    private:
//     Params p_;
//   };
//   GRASPFLOW_REGISTER_MODE(BandMode);
//
// A rule's inputs are gate inputs (by name). Its outputs are its evidence:
// what it found while scoring, handed to the chosen branch so the branch does
// not compute it again; a branch's subgraph input of the same name is bound
// to it without being listed.
#pragma once

#include <optional>

#include "graspflow/registry.h"

namespace graspflow {

/// How near a mode's evidence comes to the camera's near limit (ModeRule::clearance).
struct Clearance {
  /// How far (m) its nearest part lies beyond the near limit, less the depth
  /// noise there: at most 0 when it reaches the limit (what lies nearer has
  /// no depth).
  double margin = 0.0;
  /// Its typical (median) depth (m): how fast it comes nearer, which its
  /// nearest part, once at the limit, no longer shows.
  double depth = 0.0;
};

/// A mode's scoring rule. `score` returns the confidence in [0, 1] that the
/// frame belongs to this mode, or nullopt when the mode does not apply; it may
/// put evidence on its outputs. The gate picks the applicable mode with the
/// highest confidence (ties: the first in the gate's list) and keeps only
/// that rule's evidence. Must be pure: it is called concurrently.
class ModeRule {
 public:
  virtual ~ModeRule() = default;
  virtual std::optional<double> score(Context& ctx) const = 0;
  /// Whether the frame holds enough data for this rule to judge it at all:
  /// false when the rule could not have applied whatever was in front of the
  /// sensor (no valid depth, as with a camera inside its minimum range at the
  /// end of a reach; fewer points than the rule's smallest evidence). A frame
  /// that no rule of the gate judges and none applies to is *blind*: no
  /// evidence against the current mode, which the gate's `blind_hold_s`
  /// keeps (README, "Switching"). Inputs as for `score`; pure, concurrent.
  virtual bool judges(Context& /*ctx*/) const { return true; }
  /// How near the evidence `score` just put out comes to the camera's near
  /// limit (its minimum range); nullopt: not known. Called only on a frame
  /// the rule applied to. The gate follows it while the mode is current:
  /// when the mode's rule stops applying while its evidence was coming
  /// nearer and, at that rate, would now reach the near limit, the frame
  /// holds no evidence against the mode (the thing the hand is reaching for
  /// went out of sight by coming close) and the gate keeps the mode as
  /// through a blind frame (`blind_hold_s`). Inputs and its own outputs
  /// (Context::written) as for `score`; pure, concurrent.
  virtual std::optional<Clearance> clearance(Context& /*ctx*/) const { return std::nullopt; }
};

namespace detail {

template <class M>
concept RegistrableMode = std::is_base_of_v<ModeRule, M> && ParamStruct<typename M::Params> &&
    std::is_aggregate_v<typename M::Ports> &&
    std::is_constructible_v<M, const typename M::Params&> && requires {
      { M::spec() } -> std::same_as<ModeSpec>;
    };

template <class M>
ModeType make_mode_type() {
  using P = typename M::Params;
  ModeSpec spec = M::spec();
  const PortLists ports = port_lists<typename M::Ports>();
  for (const PortSpec& p : ports.inputs) spec.add_input(p);
  for (const PortSpec& p : ports.outputs) spec.add_output(p);
  return ModeType{
      std::move(spec),
      ParamAccess{[](ParamVisitor& v) {
        P p;
        p.visit(v);
      }},
      [](ParamVisitor& apply, const std::function<bool()>& ok) -> std::unique_ptr<ModeRule> {
        P p;
        p.visit(apply);
        if (!ok()) return nullptr;
        return std::make_unique<M>(p);
      },
      {},
      check_ports(ports)};
}

}  // namespace detail
}  // namespace graspflow

/// Registers a mode rule. Put it right after the class, in its .cc file.
#define GRASPFLOW_REGISTER_MODE(CLASS)                                                   \
  static_assert(::graspflow::detail::RegistrableMode<CLASS>,                             \
                #CLASS " must derive from graspflow::ModeRule, have a Ports struct, "   \
                       "a Params struct "                                               \
                       "with visit(ParamVisitor&), a constructor from const Params& "    \
                       "and static ModeSpec spec()");                                    \
  static const ::graspflow::detail::ModeRegistrar GRASPFLOW_CONCAT(graspflow_mode_reg_, \
                                                                   __LINE__){           \
      ::graspflow::detail::make_mode_type<CLASS>()}
