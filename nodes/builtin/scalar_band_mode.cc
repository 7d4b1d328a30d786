#include "builtin/scalar_band_mode.h"

#include <cmath>

namespace graspflow::demo {

std::optional<double> band_confidence(double v, double min, double max, double softness) {
  if (!(v >= min && v < max)) return std::nullopt;  // NaN is outside every band
  if (softness <= 0) return 1.0;
  const double distance = std::min(v - min, max - v);
  return 1.0 - std::exp(-distance / softness);
}

void ScalarBandMode::Params::visit(ParamVisitor& v) {
  v.field("min", min, "lower edge (inclusive)");
  v.field("max", max, "upper edge (exclusive)");
  v.field("softness", softness, "distance from the edge at which confidence reaches 63 %",
          Limits::at_least(0));
}

ModeSpec ScalarBandMode::spec() {
  return ModeSpec("scalar_band",
                  "The gate's 'value' lies in [min, max); hands its distance inside the band to "
                  "the branch as evidence ('inside').");
}

std::optional<double> ScalarBandMode::score(Context& ctx) const {
  const double v = ctx.get(kPorts.value).value;
  const std::optional<double> confidence = band_confidence(v, params_.min, params_.max, params_.softness);
  if (confidence) ctx.put(kPorts.inside, Scalar{std::min(v - params_.min, params_.max - v)});
  return confidence;
}

GRASPFLOW_REGISTER_MODE(ScalarBandMode);

}  // namespace graspflow::demo
