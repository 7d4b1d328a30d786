#include "builtin/scalar_nodes.h"

#include <chrono>
#include <cmath>
#include <numbers>
#include <thread>

#include "graspflow/registry.h"

namespace graspflow::demo {

namespace {
std::int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
}  // namespace

double signal_at(const SignalSpec& s, std::uint64_t i) {
  const double x = static_cast<double>(i);
  double v = s.start + s.step * x;
  if (s.period > 0) v += s.amplitude * std::sin(2.0 * std::numbers::pi * x / s.period);
  return v;
}

void busy_wait_us(double micros) {
  if (micros <= 0) return;
  const std::int64_t until = steady_ns() + static_cast<std::int64_t>(micros * 1e3);
  while (steady_ns() < until) {
  }
}

double frame_jitter_us(std::uint64_t seed, std::uint64_t frame, double max_us) {
  if (max_us <= 0) return 0.0;
  // splitmix64 of (seed, frame): cheap, stateless, deterministic.
  std::uint64_t z = seed * 0x9E3779B97F4A7C15ull + frame + 0x632BE59BD9B4E019ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return max_us * static_cast<double>(z >> 11) * 0x1.0p-53;
}

// ---------------------------------------------------------------- scalar_source

void ScalarSourceNode::Params::visit(ParamVisitor& v) {
  v.field("values", values, "emit exactly these values, one per frame (overrides the signal)");
  v.field("count", count, "frames to emit; 0 = endless", Limits::at_least(0));
  v.field("start", start, "signal offset");
  v.field("step", step, "signal slope per frame");
  v.field("amplitude", amplitude, "sine amplitude");
  v.field("period", period, "sine period in frames; 0 = no sine", Limits::at_least(0));
  v.field("noise_std", noise_std, "std of additive Gaussian noise", Limits::at_least(0));
  v.field("seed", seed, "noise seed");
  v.field("frame_hz", frame_hz, "frame rate: stamps are frame / frame_hz",
          Limits::range(0.001, 1e6));
  v.field("realtime", realtime, "pace frames to frame_hz like a live camera");
  v.field("fail_frames", fail_frames, "frame numbers whose pull throws (fault injection)");
}

NodeSpec ScalarSourceNode::spec() {
  return NodeSpec("scalar_source", "Emits one Scalar per frame: a list, or a noisy sine/ramp.")
      .concurrency(Concurrency::kSerial)
      .state("the next frame number and the noise generator")
      .example(R"(- id: source
  type: scalar_source
  params: {count: 10, amplitude: 1.0, period: 20, noise_std: 0.01, seed: 3})");
}

ScalarSourceNode::ScalarSourceNode(const Params& p)
    : params_(p), rng_(static_cast<std::uint64_t>(p.seed)) {}

bool ScalarSourceNode::pull(Context& ctx) {
  const std::uint64_t i = next_;
  if (!params_.values.empty()) {
    if (i >= params_.values.size()) return false;
  } else if (params_.count > 0 && i >= static_cast<std::uint64_t>(params_.count)) {
    return false;
  }
  ++next_;
  if (params_.realtime) {
    if (i == 0) start_ns_ = steady_ns();
    const auto due = start_ns_ + static_cast<std::int64_t>(static_cast<double>(i) * 1e9 /
                                                           params_.frame_hz);
    const auto wait = due - steady_ns();
    if (wait > 0) std::this_thread::sleep_for(std::chrono::nanoseconds(wait));
  }
  ctx.set_stamp(static_cast<double>(i) / params_.frame_hz);
  for (double f : params_.fail_frames)
    if (static_cast<std::uint64_t>(f) == i)
      throw NodeError("injected source fault at frame " + std::to_string(i));
  double value;
  if (!params_.values.empty()) {
    value = params_.values[i];
  } else {
    value = signal_at({params_.start, params_.step, params_.amplitude, params_.period}, i);
    if (params_.noise_std > 0)
      value += std::normal_distribution<double>(0.0, params_.noise_std)(rng_);
  }
  ctx.put(kPorts.value, Scalar{value});
  return true;
}
GRASPFLOW_REGISTER_NODE(ScalarSourceNode);

// ---------------------------------------------------------------- operators

void ScaleNode::Params::visit(ParamVisitor& v) {
  v.field("factor", factor, "multiplier", Limits::range(-1e9, 1e9));
  v.field("offset", offset, "added after scaling");
}
NodeSpec ScaleNode::spec() {
  return NodeSpec("scale", "out = in * factor + offset.")
      .concurrency(Concurrency::kUnlimited)
      .example(R"(- id: scale
  type: scale
  inputs: {in: source/value}
  params: {factor: 2.0, offset: 1.0})");
}
void ScaleNode::process(Context& ctx) {
  ctx.put(kPorts.out, Scalar{ctx.get(kPorts.in).value * params_.factor + params_.offset});
}
GRASPFLOW_REGISTER_NODE(ScaleNode);

NodeSpec AddNode::spec() {
  return NodeSpec("add", "sum = a + b; b is optional.")
      .concurrency(Concurrency::kUnlimited)
      .example(R"(- id: add
  type: add
  inputs: {a: source/value, b: source/value})");
}
void AddNode::process(Context& ctx) {
  const Scalar* b = ctx.get_if(kPorts.b);
  ctx.put(kPorts.sum, Scalar{ctx.get(kPorts.a).value + (b ? b->value : 0.0)});
}
GRASPFLOW_REGISTER_NODE(AddNode);

void WorkNode::Params::visit(ParamVisitor& v) {
  v.field("micros", micros, "busy time per frame, microseconds", Limits::range(0, 1e7));
  v.field("jitter_micros", jitter_micros, "extra busy time, uniform in [0, jitter) per frame",
          Limits::range(0, 1e7));
  v.field("seed", seed, "jitter seed");
}
NodeSpec WorkNode::spec() {
  return NodeSpec("work", "Spins for a seeded, jittered time, then passes its input through.")
      .concurrency(Concurrency::kUnlimited)
      .example(R"(- id: analyse
  type: work
  inputs: {in: source/value}
  params: {micros: 200, jitter_micros: 100, seed: 1})");
}
void WorkNode::process(Context& ctx) {
  busy_wait_us(params_.micros + frame_jitter_us(static_cast<std::uint64_t>(params_.seed),
                                                ctx.frame(), params_.jitter_micros));
  ctx.put(kPorts.out, ctx.share(kPorts.in));
}
GRASPFLOW_REGISTER_NODE(WorkNode);

NodeSpec RunningSumNode::spec() {
  return NodeSpec("running_sum", "Sum of all inputs so far (stateful, serial).")
      .concurrency(Concurrency::kSerial)
      .state("the sum so far")
      .example(R"(- id: total
  type: running_sum
  inputs: {in: source/value})");
}
void RunningSumNode::process(Context& ctx) {
  sum_ += ctx.get(kPorts.in).value;
  ctx.put(kPorts.sum, Scalar{sum_});
}
GRASPFLOW_REGISTER_NODE(RunningSumNode);

}  // namespace graspflow::demo
