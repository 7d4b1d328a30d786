// Example plug-in: one node type and one mode rule, registered at load time.
//
// `clamp` limits a Scalar to [lo, hi]. The `parity` mode applies when the
// gate's integer-rounded `value` leaves `remainder` after division by
// `modulus`; two instances (even, odd) split a stream in graphs/parity.yaml.
#include <cmath>
#include <graspflow/mode.h>
#include <graspflow/node.h>
#include <graspflow/registry.h>

namespace example {

/// Plain function, testable without a graph.
double clamp_value(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }

/// Ports of `clamp`: one member per port; the registry lists them.
struct ClampPorts {
  graspflow::Input<graspflow::Scalar> in{"in", "value to clamp"};
  graspflow::Output<graspflow::Scalar> out{"out", "value limited to [lo, hi]"};
};

class ClampNode final : public graspflow::Node, public graspflow::WithPorts<ClampPorts> {
 public:
  struct Params {
    double lo = 0.0;
    double hi = 1.0;
    void visit(graspflow::ParamVisitor& v) {
      v.field("lo", lo, "lower limit");
      v.field("hi", hi, "upper limit");
    }
  };
  static graspflow::NodeSpec spec() {
    return graspflow::NodeSpec("clamp", "Limits a Scalar to [lo, hi] (example plug-in).")
        .concurrency(graspflow::Concurrency::kUnlimited)
        .example(R"(- id: clamp
  type: clamp
  inputs: {in: source/value}
  params: {lo: 0.0, hi: 1.0})");
  }
  explicit ClampNode(const Params& p) : params_(p) {
    if (params_.lo > params_.hi) throw std::invalid_argument("clamp: lo > hi");
  }
  void process(graspflow::Context& ctx) override {
    ctx.put(kPorts.out,
            graspflow::Scalar{clamp_value(ctx.get(kPorts.in).value, params_.lo, params_.hi)});
  }

 private:
  Params params_;
};
GRASPFLOW_REGISTER_NODE(ClampNode);

struct ParityPorts {
  graspflow::Input<graspflow::Scalar> value{"value", "value to test (the gate's input)"};
};

class ParityMode final : public graspflow::ModeRule, public graspflow::WithPorts<ParityPorts> {
 public:
  struct Params {
    int modulus = 2;
    int remainder = 0;
    void visit(graspflow::ParamVisitor& v) {
      v.field("modulus", modulus, "divisor", graspflow::Limits::range(1, 1000000));
      v.field("remainder", remainder, "remainder that selects this mode",
              graspflow::Limits::at_least(0));
    }
  };
  static graspflow::ModeSpec spec() {
    return graspflow::ModeSpec("parity", "round(value) mod modulus == remainder (example plug-in).");
  }
  explicit ParityMode(const Params& p) : params_(p) {}
  std::optional<double> score(graspflow::Context& ctx) const override {
    const double v = ctx.get(kPorts.value).value;
    if (!std::isfinite(v)) return std::nullopt;
    const long long r = std::llround(v) % params_.modulus;
    return (r + params_.modulus) % params_.modulus == params_.remainder ? std::optional(1.0)
                                                                         : std::nullopt;
  }

 private:
  Params params_;
};
GRASPFLOW_REGISTER_MODE(ParityMode);

}  // namespace example
