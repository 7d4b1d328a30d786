// Small scalar nodes: a signal source and pure/stateful operators. They are
// the demo graph's building blocks and the framework tests' test nodes; each
// is a thin adapter over a plain function declared here.
//
// Example config (graphs/demo.yaml):
//   - id: source
//     type: scalar_source
//     params: {count: 600, amplitude: 1.0, period: 120, noise_std: 0.05, seed: 7}
//   - id: scale
//     type: scale
//     inputs: {in: source/value}     # Scalar
//     params: {factor: 2.0}
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "graspflow/node.h"

namespace graspflow::demo {

// ---------------------------------------------------------------- functions

struct SignalSpec {
  double start = 0.0;
  double step = 0.0;
  double amplitude = 1.0;
  double period = 120.0;  ///< frames per sine period; 0 = no sine
};
/// Noise-free signal value at frame i: start + step*i + amplitude*sin(2*pi*i/period).
double signal_at(const SignalSpec& spec, std::uint64_t i);

/// Spins the calling thread for about `micros` microseconds (simulated work).
void busy_wait_us(double micros);

/// Deterministic per-frame jitter in [0, max_us): the same (seed, frame) gives the same value.
double frame_jitter_us(std::uint64_t seed, std::uint64_t frame, double max_us);

// ---------------------------------------------------------------- nodes

/// Ports of ScalarSourceNode.
struct ScalarSourcePorts {
  Output<Scalar> value{"value", "the frame's value"};
};
/// Emits one Scalar per frame: a listed sequence, or a sampled signal with
/// seeded Gaussian noise. Optionally paced to `frame_hz` (live).
class ScalarSourceNode final : public SourceNode, public WithPorts<ScalarSourcePorts> {
 public:
  struct Params {
    std::vector<double> values;
    std::int64_t count = 100;
    double start = 0.0, step = 0.0, amplitude = 1.0, period = 120.0;
    double noise_std = 0.0;
    std::int64_t seed = 1;
    double frame_hz = 60.0;
    bool realtime = false;
    std::vector<double> fail_frames;  ///< frames whose pull throws (fault injection)
    void visit(ParamVisitor& v);
  };
  static NodeSpec spec();
  explicit ScalarSourceNode(const Params& p);
  bool pull(Context& ctx) override;
  bool paces_itself() const override { return params_.realtime; }

 private:
  Params params_;
  std::mt19937_64 rng_;
  std::uint64_t next_ = 0;
  std::int64_t start_ns_ = 0;
};

/// Ports of ScaleNode.
struct ScalePorts {
  Input<Scalar> in{"in", "value to scale"};
  Output<Scalar> out{"out", "in * factor + offset"};
};
/// out = in * factor + offset.
class ScaleNode final : public Node, public WithPorts<ScalePorts> {
 public:
  struct Params {
    double factor = 1.0;
    double offset = 0.0;
    void visit(ParamVisitor& v);
  };
  static NodeSpec spec();
  explicit ScaleNode(const Params& p) : params_(p) {}
  void process(Context& ctx) override;

 private:
  Params params_;
};

/// Ports of AddNode.
struct AddPorts {
  Input<Scalar> a{"a", "first term"};
  OptionalInput<Scalar> b{"b", "second term; 0 when absent"};
  Output<Scalar> sum{"sum", "a + b"};
};
/// out = a + b (b optional: absent counts as 0).
class AddNode final : public Node, public WithPorts<AddPorts> {
 public:
  using Params = NoParams;
  static NodeSpec spec();
  explicit AddNode(const Params&) {}
  void process(Context& ctx) override;
};

/// Ports of WorkNode.
struct WorkPorts {
  Input<Scalar> in{"in", "value passed through"};
  Output<Scalar> out{"out", "same value"};
};
/// Passes its input through after spinning for a (seeded, jittered) time.
class WorkNode final : public Node, public WithPorts<WorkPorts> {
 public:
  struct Params {
    double micros = 100.0;
    double jitter_micros = 0.0;
    std::int64_t seed = 1;
    void visit(ParamVisitor& v);
  };
  static NodeSpec spec();
  explicit WorkNode(const Params& p) : params_(p) {}
  void process(Context& ctx) override;

 private:
  Params params_;
};

/// Ports of RunningSumNode.
struct RunningSumPorts {
  Input<Scalar> in{"in", "value to add"};
  Output<Scalar> sum{"sum", "sum of all values so far"};
};
/// Running sum of its inputs in arrival order (stateful, serial).
class RunningSumNode final : public Node, public WithPorts<RunningSumPorts> {
 public:
  using Params = NoParams;
  static NodeSpec spec();
  explicit RunningSumNode(const Params&) {}
  void process(Context& ctx) override;

 private:
  double sum_ = 0.0;
};

}  // namespace graspflow::demo
