// Node types that exist for the tests only (fault injection), in their own
// library (graspflow_test_nodes) so the production registry does not hold them.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "graspflow/mode.h"
#include "graspflow/node.h"

namespace graspflow::test {

/// Ports of FaultNode.
struct FaultPorts {
  Input<Scalar> in{"in", "value passed through"};
  Output<Scalar> out{"out", "same value"};
};
/// Passes its input through; throws on chosen frames (fault injection for tests).
class FaultNode final : public Node, public WithPorts<FaultPorts> {
 public:
  struct Params {
    std::vector<double> frames;  ///< frame numbers that fail
    std::int64_t every = 0;      ///< also fail every N-th frame (0 = never)
    std::string message = "injected fault";
    void visit(ParamVisitor& v);
  };
  static NodeSpec spec();
  explicit FaultNode(const Params& p) : params_(p) {}
  void process(Context& ctx) override;

 private:
  Params params_;
};

/// Ports of BlindBandMode.
struct BlindBandPorts {
  Input<Scalar> value{"value", "the value the band tests"};
};
/// Mode rule `blind_band`: applies (confidence 1) when the value lies in
/// [min, max); a value with |value| >= blind_from stands for a frame the
/// sensor saw nothing in: the rule does not judge it (ModeRule::judges).
class BlindBandMode final : public ModeRule, public WithPorts<BlindBandPorts> {
 public:
  struct Params {
    double min = -1e300, max = 1e300, blind_from = 1e300;
    void visit(ParamVisitor& v);
  };
  static ModeSpec spec();
  explicit BlindBandMode(const Params& p) : params_(p) {}
  std::optional<double> score(Context& ctx) const override;
  bool judges(Context& ctx) const override;

 private:
  Params params_;
};

/// Mode rule `approach_band`: the value is the distance of the thing the
/// hand reaches for; the rule applies (confidence 1) when it lies in
/// [near, far) and says how near it comes to the near limit `near`
/// (ModeRule::clearance: margin value - near, depth value).
class ApproachBandMode final : public ModeRule, public WithPorts<BlindBandPorts> {
 public:
  struct Params {
    double near = 0.1, far = 1.0;
    void visit(ParamVisitor& v);
  };
  static ModeSpec spec();
  explicit ApproachBandMode(const Params& p) : params_(p) {}
  std::optional<double> score(Context& ctx) const override;
  std::optional<Clearance> clearance(Context& ctx) const override;

 private:
  Params params_;
};

/// Referencing this keeps the test-node library (and its registrars) loaded.
const char* test_nodes_library();

}  // namespace graspflow::test
