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

/// Emits one Scalar per frame: a listed sequence, or a sampled signal with
/// seeded Gaussian noise. Optionally paced to `frame_hz` (live).
class ScalarSourceNode final : public SourceNode {
 public:
  static constexpr Output<Scalar> kValue{"value", "the frame's value"};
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

 private:
  Params params_;
  std::mt19937_64 rng_;
  std::uint64_t next_ = 0;
  std::int64_t start_ns_ = 0;
};

/// out = in * factor + offset.
class ScaleNode final : public Node {
 public:
  static constexpr Input<Scalar> kIn{"in", "value to scale"};
  static constexpr Output<Scalar> kOut{"out", "in * factor + offset"};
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

/// out = a + b (b optional: absent counts as 0).
class AddNode final : public Node {
 public:
  static constexpr Input<Scalar> kA{"a", "first term"};
  static constexpr OptionalInput<Scalar> kB{"b", "second term; 0 when absent"};
  static constexpr Output<Scalar> kSum{"sum", "a + b"};
  using Params = NoParams;
  static NodeSpec spec();
  explicit AddNode(const Params&) {}
  void process(Context& ctx) override;
};

/// Passes its input through; throws on chosen frames (fault injection for tests).
class FaultNode final : public Node {
 public:
  static constexpr Input<Scalar> kIn{"in", "value passed through"};
  static constexpr Output<Scalar> kOut{"out", "same value"};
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

/// Passes its input through after spinning for a (seeded, jittered) time.
class WorkNode final : public Node {
 public:
  static constexpr Input<Scalar> kIn{"in", "value passed through"};
  static constexpr Output<Scalar> kOut{"out", "same value"};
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

/// Running sum of its inputs in arrival order (stateful, serial).
class RunningSumNode final : public Node {
 public:
  static constexpr Input<Scalar> kIn{"in", "value to add"};
  static constexpr Output<Scalar> kSum{"sum", "sum of all values so far"};
  using Params = NoParams;
  static NodeSpec spec();
  explicit RunningSumNode(const Params&) {}
  void process(Context& ctx) override;

 private:
  double sum_ = 0.0;
};

}  // namespace graspflow::demo
