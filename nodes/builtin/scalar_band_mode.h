// Mode rule `scalar_band`: the frame belongs to the mode when the gate's
// `value` input lies in [min, max). Confidence grows with the distance from
// the band's nearer edge: 1 - exp(-distance / softness), or 1 when softness is 0.
//
// Example (in a mode_gate's `modes:`):
//   high: {rule: scalar_band, params: {min: 0.5}, subgraph: modes/demo_high.yaml}
#pragma once

#include <limits>
#include <optional>

#include "graspflow/mode.h"

namespace graspflow::demo {

/// Confidence that v belongs to [min, max); nullopt outside.
std::optional<double> band_confidence(double v, double min, double max, double softness);

/// Ports of ScalarBandMode.
struct ScalarBandModePorts {
  Input<Scalar> value{"value", "the value the band tests"};
  Output<Scalar> inside{"inside", "evidence: distance from the band's nearer edge"};
};
class ScalarBandMode final : public ModeRule, public WithPorts<ScalarBandModePorts> {
 public:
  struct Params {
    double min = -std::numeric_limits<double>::infinity();
    double max = std::numeric_limits<double>::infinity();
    double softness = 0.0;
    void visit(ParamVisitor& v);
  };
  static ModeSpec spec();
  explicit ScalarBandMode(const Params& p) : params_(p) {}
  std::optional<double> score(Context& ctx) const override;

 private:
  Params params_;
};

}  // namespace graspflow::demo
