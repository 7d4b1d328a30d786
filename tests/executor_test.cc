// Execution on the TBB flow graph: frame order, exactly one outcome per
// frame under concurrency and injected failures, gating, fan-in, both
// backpressure policies, stop and frame limits.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <map>
#include <set>

#include <nlohmann/json.hpp>

#include "graspflow/registry.h"
#include "support/graph_harness.h"

namespace graspflow::test {
namespace {

using ::testing::HasSubstr;

std::string values_list(int n, const std::function<double(int)>& f) {
  std::string out = "[";
  for (int i = 0; i < n; ++i) out += (i ? ", " : "") + std::to_string(f(i));
  return out + "]";
}

// Values alternate: frame i is high (1.0+) when i % 3 == 0, low when i % 3 == 1, zero else.
double pattern(int i) { return i % 3 == 0 ? 1.0 + i : (i % 3 == 1 ? -1.0 - i : 0.0); }

// The pattern source and a gate on its value; `modes` and `rest` complete it.
std::string pattern_gate_graph(int frames, const std::string& modes, const std::string& rest) {
  return R"(execution: {max_in_flight: 8, threads: 2}
nodes:
  - id: source
    type: scalar_source
    params: {values: )" +
         values_list(frames, pattern) + R"(}
  - id: gate
    type: mode_gate
    inputs: {value: source/value}
    modes:
)" + modes + rest;
}

std::string gated_graph(int frames, const std::string& extra_high = "") {
  return pattern_gate_graph(frames, R"(      high: {rule: scalar_band, params: {min: 0.5}, subgraph: modules/double.yaml,
             inputs: {value: source/value}}
      low:  {rule: scalar_band, params: {max: -0.5}, subgraph: modules/negate_slow.yaml,
             inputs: {value: source/value}}
)", R"(  - id: merge
    type: add
    inputs: {a: source/value, b: high/result}
)" + extra_high);
}

TEST(Executor, GateRoutesEachFrameToExactlyOneBranch) {
  const int n = 90;
  const auto r = run_graph(gated_graph(n), {"high/result", "low/result", "merge/sum"});
  ASSERT_EQ(r.records.size(), static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const auto& rec = r.records[i];
    ASSERT_EQ(rec.frame, static_cast<std::uint64_t>(i));
    const double v = pattern(i);
    if (i % 3 == 0) {
      EXPECT_EQ(rec.mode, "high");
      EXPECT_EQ(rec.outcome, Outcome::kProcessed);
      ASSERT_TRUE(r.values.at("high/result")[i].has_value());
      EXPECT_DOUBLE_EQ(*r.values.at("high/result")[i], 2 * v);
      EXPECT_FALSE(r.values.at("low/result")[i].has_value());
      EXPECT_DOUBLE_EQ(*r.values.at("merge/sum")[i], 3 * v);  // optional input present
    } else if (i % 3 == 1) {
      EXPECT_EQ(rec.mode, "low");
      EXPECT_EQ(rec.outcome, Outcome::kProcessed);
      EXPECT_DOUBLE_EQ(*r.values.at("low/result")[i], -v);
      EXPECT_FALSE(r.values.at("high/result")[i].has_value());
      EXPECT_DOUBLE_EQ(*r.values.at("merge/sum")[i], v);  // optional input absent
    } else {
      EXPECT_EQ(rec.mode, "none");
      EXPECT_EQ(rec.outcome, Outcome::kGated);
      EXPECT_FALSE(r.values.at("high/result")[i].has_value());
      EXPECT_FALSE(r.values.at("low/result")[i].has_value());
    }
  }
  // The profiler shows the work the gate avoided.
  const auto& dbl = node_profile(r.report, "high/double");
  EXPECT_EQ(dbl.calls, 30u);
  EXPECT_EQ(dbl.not_invoked, 60u);
  const auto& slow = node_profile(r.report, "low/slow");
  EXPECT_EQ(slow.calls, 30u);
  EXPECT_EQ(slow.not_invoked, 60u);
  ASSERT_EQ(r.report.modes.size(), 3u);
  EXPECT_EQ(r.report.modes[0].name, "high");
  EXPECT_EQ(r.report.modes[0].frames, 30u);
  // Gated bodies run on high frames: high/double and merge (downstream of the gate).
  EXPECT_EQ(r.report.modes[0].invocations, 30u * 2);
  EXPECT_EQ(r.report.modes[0].avoided, 30u * 2);  // the 2 low nodes, per high frame
  EXPECT_EQ(r.report.modes[2].name, "none");
  EXPECT_EQ(r.report.modes[2].avoided, 30u * 3);
  EXPECT_EQ(r.report.processed, 60u);
  EXPECT_EQ(r.report.gated, 30u);
}

// The gate's policy: fallback modes are consulted only when no other applies;
// under `policy: confidence` every mode competes and the most confident wins.
std::string policy_graph(const std::string& params) {
  return R"(nodes:
  - {id: source, type: scalar_source, params: {values: [1, 3, -1]}}
  - id: gate
    type: mode_gate
    inputs: {value: source/value}
    params: )" + params + R"(
    modes:
      near: {rule: scalar_band, params: {min: 0, softness: 10}}
      far: {rule: scalar_band, params: {min: 2}}
)";
}

TEST(Executor, GatePolicyDecidesWhetherFallbackModesCompete) {
  // Confidence of near: 1 - exp(-v / 10) (0.10 at 1, 0.26 at 3); far: 1 from 2 up.
  using V = std::vector<std::string>;
  EXPECT_EQ(run_graph(policy_graph("{policy: confidence}")).modes(), (V{"near", "far", "none"}));
  EXPECT_EQ(run_graph(policy_graph("{policy: fallback, fallback: [far]}")).modes(),
            (V{"near", "near", "none"}));
  EXPECT_EQ(run_graph(policy_graph("{policy: fallback, fallback: [near]}")).modes(),
            (V{"near", "far", "none"}));
  // A fallback list means nothing under policy confidence.
  EXPECT_EQ(run_graph(policy_graph("{policy: confidence, fallback: [far]}")).modes(),
            (V{"near", "far", "none"}));
}

TEST(Executor, GatePolicyErrorsNameTheGateAndTheValue) {
  auto d = diagnostics_of(policy_graph("{fallback: [farr]}"));
  ASSERT_FALSE(d.empty());
  EXPECT_TRUE(any_message(d, "params.fallback names 'farr', which is not one of this gate's "
                             "modes (near, far)"))
      << d[0].message;
  EXPECT_EQ(d[0].node, "gate");
  d = diagnostics_of(policy_graph("{policy: loudest}"));
  ASSERT_FALSE(d.empty());
  EXPECT_TRUE(any_message(d, "loudest")) << d[0].message;
  EXPECT_TRUE(any_message(d, "fallback")) << d[0].message;
}

TEST(Executor, UnchosenBranchesDoNoWork) {
  // A branch whose node fails on every frame it runs: it must never run.
  const std::string graph = R"(nodes:
  - {id: source, type: scalar_source, params: {values: [1, 2, 3, 4, 5]}}
  - id: gate
    type: mode_gate
    inputs: {value: source/value}
    modes:
      pos: {rule: scalar_band, params: {min: 0}}
      neg: {rule: scalar_band, params: {max: 0}, subgraph: modules/always_fails.yaml,
            inputs: {value: source/value}}
)";
  const auto r = run_graph(graph);
  EXPECT_EQ(r.count(Outcome::kProcessed), 5u);
  EXPECT_EQ(r.count(Outcome::kFailed), 0u);
  EXPECT_EQ(node_profile(r.report, "neg/boom").calls, 0u);
  EXPECT_EQ(node_profile(r.report, "neg/boom").not_invoked, 5u);
}

TEST(Executor, OrderAndExactlyOneOutcomeUnderConcurrencyAndFailures) {
  const int n = 300;
  const std::string graph = R"(execution: {max_in_flight: 16, threads: 2}
nodes:
  - id: source
    type: scalar_source
    params: {values: )" + values_list(n, pattern) + R"(, fail_frames: [5, 123]}
  - id: jitter
    type: work
    inputs: {in: source/value}
    params: {micros: 5, jitter_micros: 200, seed: 11}
  - id: fault
    type: fault
    inputs: {in: jitter/out}
    params: {every: 7, frames: [10, 250]}
  - id: gate
    type: mode_gate
    inputs: {value: fault/out}
    modes:
      high: {rule: scalar_band, params: {min: 0.5}, subgraph: modules/double.yaml,
             inputs: {value: fault/out}}
      low:  {rule: scalar_band, params: {max: -0.5}, subgraph: modules/negate_slow.yaml,
             inputs: {value: fault/out}}
)";
  const auto r = run_graph(graph);
  ASSERT_EQ(r.records.size(), static_cast<std::size_t>(n));
  std::set<int> expected_failures = {5, 123, 10, 250};
  for (int i = 0; i < n; i += 7) expected_failures.insert(i);
  for (int i = 0; i < n; ++i) {
    const auto& rec = r.records[i];
    ASSERT_EQ(rec.frame, static_cast<std::uint64_t>(i)) << "frames left out of order";
    if (expected_failures.count(i)) {
      EXPECT_EQ(rec.outcome, Outcome::kFailed) << i;
      EXPECT_EQ(rec.failed_node, (i == 5 || i == 123) ? "source" : "fault") << i;
      EXPECT_THAT(rec.error, HasSubstr("at frame " + std::to_string(i)));
    } else {
      EXPECT_EQ(rec.outcome, i % 3 == 2 ? Outcome::kGated : Outcome::kProcessed) << i;
    }
  }
  EXPECT_EQ(r.report.failed, expected_failures.size());
  EXPECT_EQ(r.report.processed + r.report.gated + r.report.failed, static_cast<std::uint64_t>(n));
  EXPECT_EQ(node_profile(r.report, "fault").failures, expected_failures.size() - 2);
  EXPECT_EQ(node_profile(r.report, "fault").skipped, 2u);  // the source failed first
}

TEST(Executor, RequiredInputFromABranchGatesTheConsumer) {
  // 'after' sits outside the subgraphs but requires the 'up' branch's output:
  // it runs on 'up' frames only. 'post' reads it optionally and runs always.
  const std::string graph = R"(nodes:
  - {id: source, type: scalar_source, params: {values: [1, -1, 2, -2]}}
  - id: gate
    type: mode_gate
    inputs: {value: source/value}
    modes:
      up: {rule: scalar_band, params: {min: 0}, subgraph: modules/double.yaml,
           inputs: {value: source/value}}
  - {id: after, type: add, inputs: {a: up/result, b: source/value}}
  - {id: post, type: add, inputs: {a: source/value, b: after/sum}}
)";
  const auto r = run_graph(graph, {"after/sum", "post/sum"});
  ASSERT_EQ(r.records.size(), 4u);
  EXPECT_EQ(r.modes(), (std::vector<std::string>{"up", "none", "up", "none"}));
  EXPECT_DOUBLE_EQ(*r.values.at("after/sum")[0], 3.0);
  EXPECT_FALSE(r.values.at("after/sum")[1].has_value());
  EXPECT_DOUBLE_EQ(*r.values.at("after/sum")[2], 6.0);
  EXPECT_DOUBLE_EQ(*r.values.at("post/sum")[0], 4.0);
  EXPECT_DOUBLE_EQ(*r.values.at("post/sum")[1], -1.0);
  EXPECT_DOUBLE_EQ(*r.values.at("post/sum")[3], -2.0);
  EXPECT_EQ(node_profile(r.report, "after").calls, 2u);
  EXPECT_EQ(node_profile(r.report, "after").not_invoked, 2u);
  EXPECT_EQ(node_profile(r.report, "post").calls, 4u);
}

TEST(Executor, FanInJoinsWaitForEveryInput) {
  const std::string graph = R"(execution: {max_in_flight: 8, threads: 2}
nodes:
  - {id: source, type: scalar_source, params: {values: )" +
                            values_list(100, [](int i) { return i; }) + R"(}}
  - {id: slow, type: work, inputs: {in: source/value}, params: {micros: 0, jitter_micros: 300}}
  - {id: twice, type: scale, inputs: {in: slow/out}, params: {factor: 2}}
  - {id: thrice, type: scale, inputs: {in: source/value}, params: {factor: 3}}
  - {id: sum, type: add, inputs: {a: twice/out, b: thrice/out}}
)";
  const auto r = run_graph(graph, {"sum/sum"});
  ASSERT_EQ(r.records.size(), 100u);
  for (int i = 0; i < 100; ++i) {
    EXPECT_EQ(r.records[i].outcome, Outcome::kProcessed);
    EXPECT_EQ(r.records[i].mode, "none");
    ASSERT_TRUE(r.values.at("sum/sum")[i].has_value());
    EXPECT_DOUBLE_EQ(*r.values.at("sum/sum")[i], 5.0 * i);
  }
}

TEST(Executor, SerialStatefulNodeAfterTheSourceSeesFramesInOrder) {
  // Many frames in flight on two threads, a jittery parallel node beside it:
  // a running sum fed by the source must still add frame 0, 1, 2, ... in
  // order (its value at frame i is 0 + 1 + ... + i). Frames used to overtake
  // each other in the graph's entry under load.
  const int n = 3000;
  const std::string graph = R"(execution: {max_in_flight: 16, threads: 2}
nodes:
  - {id: source, type: scalar_source, params: {values: )" +
                            values_list(n, [](int i) { return i; }) + R"(}}
  - {id: acc, type: running_sum, inputs: {in: source/value}}
  - {id: busy, type: work, inputs: {in: source/value}, params: {micros: 0, jitter_micros: 50}}
)";
  const auto r = run_graph(graph, {"acc/sum"});
  ASSERT_EQ(r.records.size(), static_cast<std::size_t>(n));
  int wrong = 0;
  std::string first;  // the first frames that saw a wrong sum, and the sum
  for (int i = 0; i < n; ++i) {
    ASSERT_TRUE(r.values.at("acc/sum")[i].has_value()) << i;
    const double sum = *r.values.at("acc/sum")[i];
    if (sum != 0.5 * i * (i + 1) && ++wrong <= 4)
      first += " frame " + std::to_string(i) + ": " + std::to_string(sum);
  }
  EXPECT_EQ(wrong, 0) << first;
}

TEST(Executor, SerialStatefulNodeInABranchSeesOnlyItsFrames) {
  const int n = 60;
  const std::string graph = R"(execution: {max_in_flight: 8, threads: 2}
nodes:
  - {id: source, type: scalar_source, params: {values: )" + values_list(n, pattern) + R"(}}
  - id: gate
    type: mode_gate
    inputs: {value: source/value}
    modes:
      high: {rule: scalar_band, params: {min: 0.5}, subgraph: modules/sum.yaml,
             inputs: {value: source/value}}
)";
  const auto r = run_graph(graph, {"high/total/sum"});
  double expected = 0, last = 0;
  for (int i = 0; i < n; i += 3) expected += pattern(i);
  for (const auto& v : r.values.at("high/total/sum"))
    if (v) last = std::max(last, *v);
  EXPECT_DOUBLE_EQ(last, expected);
  EXPECT_EQ(node_profile(r.report, "high/total").calls, 20u);
}

TEST(Executor, SerialStatefulNodeInABranchBehindAParallelNodeSeesItsFramesInOrder) {
  // Two branches on a pattern of values, each a jittery parallel node and a
  // running sum behind it, 16 frames in flight on two threads: each sum must
  // add its branch's frames in frame order, so at frame i it holds the sum of
  // that branch's values up to i. The gate numbers each serial node's frames;
  // a sequencer in front of the node restores that order.
  const int n = 3000;
  const std::string graph = R"(execution: {max_in_flight: 16, threads: 2}
nodes:
  - {id: source, type: scalar_source, params: {values: )" + values_list(n, pattern) + R"(}}
  - id: gate
    type: mode_gate
    inputs: {value: source/value}
    modes:
      high: {rule: scalar_band, params: {min: 0.5}, subgraph: modules/busy_sum.yaml,
             inputs: {value: source/value}}
      low:  {rule: scalar_band, params: {max: -0.5}, subgraph: modules/busy_sum.yaml,
             inputs: {value: source/value}}
)";
  const auto r = run_graph(graph, {"high/total/sum", "low/total/sum"});
  ASSERT_EQ(r.records.size(), static_cast<std::size_t>(n));
  double high = 0, low = 0;
  int wrong = 0, seen = 0;
  std::string first;
  for (int i = 0; i < n; ++i) {
    const double v = pattern(i);
    const char* port = v >= 0.5 ? "high/total/sum" : (v <= -0.5 ? "low/total/sum" : nullptr);
    if (port == nullptr) continue;
    (v >= 0.5 ? high : low) += v;
    const auto& got = r.values.at(port)[i];
    ASSERT_TRUE(got.has_value()) << "frame " << i << " " << port;
    ++seen;
    if (*got != (v >= 0.5 ? high : low) && ++wrong <= 4)
      first += " frame " + std::to_string(i) + ": " + std::to_string(*got);
  }
  EXPECT_EQ(seen, 2 * n / 3);
  EXPECT_EQ(wrong, 0) << first;
}

TEST(Executor, BlockPolicyProcessesEveryFrame) {
  const std::string graph = R"(execution: {max_in_flight: 2, policy: block, threads: 2}
nodes:
  - {id: source, type: scalar_source, params: {count: 40}}
  - {id: slow, type: work, inputs: {in: source/value}, params: {micros: 1000}}
)";
  const auto r = run_graph(graph);
  ASSERT_EQ(r.records.size(), 40u);
  EXPECT_EQ(r.report.dropped, 0u);
  EXPECT_EQ(r.report.processed, 40u);
  EXPECT_EQ(r.report.policy, "block");
}

TEST(Executor, LatestPolicyDropsTheOldestAndCountsExactly) {
  // 400 frames offered at 4 kHz (0.1 s) to a 5 ms node, one frame in flight:
  // the graph cannot keep up, so frames are dropped rather than queued.
  const std::string graph = R"(execution: {max_in_flight: 1, policy: latest, threads: 2}
nodes:
  - {id: source, type: scalar_source, params: {count: 400, frame_hz: 4000, realtime: true}}
  - {id: slow, type: running_sum, inputs: {in: busy/out}}
  - {id: busy, type: work, inputs: {in: source/value}, params: {micros: 5000}}
)";
  const auto r = run_graph(graph);
  ASSERT_EQ(r.records.size(), 400u);
  std::uint64_t dropped = 0;
  for (std::size_t i = 0; i < r.records.size(); ++i) {
    ASSERT_EQ(r.records[i].frame, i);
    if (r.records[i].outcome == Outcome::kDropped) {
      ++dropped;
      EXPECT_THAT(r.records[i].error, HasSubstr("policy latest"));
    } else {
      EXPECT_EQ(r.records[i].outcome, Outcome::kProcessed);
    }
  }
  EXPECT_EQ(dropped, r.report.dropped);
  EXPECT_GT(dropped, 0u);
  // One frame in flight at 5 ms each bounds what can have been processed.
  EXPECT_LE(static_cast<double>(r.report.processed) * 0.005, r.report.wall_s + 0.005);
  EXPECT_EQ(r.report.processed + r.report.dropped, 400u);
  EXPECT_EQ(node_profile(r.report, "busy").calls, r.report.processed);
  // The newest frame is never the one dropped: the last frame is processed.
  EXPECT_EQ(r.records.back().outcome, Outcome::kProcessed);
}

TEST(Executor, StopFlagEndsCleanlyWithEveryPulledFrameDelivered) {
  std::atomic<bool> stop{false};
  RunOptions options;
  options.stop = &stop;
  std::uint64_t seen = 0;
  options.on_frame = [&](const FrameRecord& r) {
    EXPECT_EQ(r.frame, seen++);
    if (r.frame == 9) stop.store(true);
  };
  Graph graph = Graph::from_string(R"(nodes:
  - {id: source, type: scalar_source, params: {count: 0}}
  - {id: slow, type: work, inputs: {in: source/value}, params: {micros: 200}}
)");
  const RunReport report = graph.run(options);
  EXPECT_GE(seen, 10u);
  EXPECT_LT(seen, 10u + 8u);  // at most the frames already in flight
  EXPECT_EQ(report.frames, seen);
}

TEST(Executor, MaxFramesAgainOnEveryRun) {
  RunOptions options;
  options.max_frames = 7;
  Graph graph = Graph::from_string(R"(nodes:
  - {id: source, type: scalar_source, params: {count: 0}}
)");
  EXPECT_EQ(graph.run(options).frames, 7u);
  EXPECT_EQ(graph.run(options).frames, 7u);  // a second run starts from a fresh source
}

TEST(Executor, SourceOnlyGraphDeliversFrames) {
  const auto r = run_graph(R"(nodes:
  - {id: source, type: scalar_source, params: {count: 5}}
  - {id: console, type: console_sink}
)");
  ASSERT_EQ(r.records.size(), 5u);
  EXPECT_EQ(r.count(Outcome::kProcessed), 5u);
}

TEST(Executor, TraceHasATrackPerNode) {
  RunOptions options;
  options.trace = true;
  const auto r = run_graph(gated_graph(9), {}, options);
  ASSERT_EQ(r.report.tracks.size(), r.report.nodes.size() + 1);
  EXPECT_EQ(r.report.tracks[0], "frames");
  std::set<int> tracks;
  for (const auto& s : r.report.spans) tracks.insert(s.track);
  EXPECT_TRUE(tracks.count(0));
  const std::string json = r.report.trace_json();
  EXPECT_THAT(json, HasSubstr("\"traceEvents\""));
  EXPECT_THAT(json, HasSubstr("\"thread_name\""));
  EXPECT_THAT(json, HasSubstr("high/double"));
  // Frames are async begin/end pairs keyed by frame (they overlap in flight)
  // with a flow arrow from the source's step to the last step; nodes are
  // complete events.
  const auto doc = nlohmann::json::parse(json);
  std::map<std::uint64_t, int> begins, ends, flow_starts, flow_ends;
  for (const auto& e : doc["traceEvents"]) {
    const std::string ph = e["ph"];
    if (ph == "M") continue;
    if (e["tid"] == 0) {
      EXPECT_EQ(e["cat"], "frame");
      EXPECT_TRUE(ph == "b" || ph == "e") << e.dump();
      (ph == "b" ? begins : ends)[e["id"].get<std::uint64_t>()]++;
    } else if (ph == "s" || ph == "f") {
      EXPECT_EQ(e["cat"], "flow");
      if (ph == "s") {
        EXPECT_EQ(e["tid"], 1) << "the source is node 0, track 1";
      }
      (ph == "s" ? flow_starts : flow_ends)[e["id"].get<std::uint64_t>()]++;
    } else {
      EXPECT_EQ(ph, "X") << e.dump();
    }
  }
  EXPECT_EQ(begins.size(), 9u);
  EXPECT_EQ(begins, ends);
  EXPECT_EQ(flow_starts.size(), 9u);
  EXPECT_EQ(flow_starts, flow_ends);
}

TEST(Executor, AStreamedTraceGetsEverySpanAndKeepsNone) {
  RunOptions kept;
  kept.trace = true;
  const auto a = run_graph(gated_graph(30), {}, kept);
  RunOptions streamed;
  std::vector<TraceSpan> spans;
  streamed.on_span = [&](const TraceSpan& s) { spans.push_back(s); };
  const auto b = run_graph(gated_graph(30), {}, streamed);
  EXPECT_TRUE(b.report.spans.empty());
  ASSERT_EQ(spans.size(), a.report.spans.size());
  for (std::size_t i = 0; i < spans.size(); ++i) {
    EXPECT_EQ(spans[i].track, a.report.spans[i].track) << i;
    EXPECT_EQ(spans[i].frame, a.report.spans[i].frame) << i;
    EXPECT_EQ(spans[i].name, a.report.spans[i].name) << i;
  }
  // The pieces make the same document as trace_json.
  std::string doc = RunReport::trace_prologue(a.report.tracks);
  for (const auto& s : a.report.spans) doc += "," + RunReport::trace_event(s);
  EXPECT_EQ(doc + RunReport::trace_epilogue(), a.report.trace_json());
}

TEST(LatencySketch, ExactWhenShortWithinHalfAPercentWhenLongAndBounded) {
  LatencySketch small;
  std::vector<double> values;
  for (int i = 0; i < 1000; ++i) {
    const double v = 0.01 * ((i * 7919) % 1000) + 0.5;
    small.add(v);
    values.push_back(v);
  }
  const LatencyStats exact = LatencyStats::from_samples(values);
  const LatencyStats s = small.stats();
  EXPECT_EQ(s.count, exact.count);
  EXPECT_DOUBLE_EQ(s.p50_ms, exact.p50_ms);
  EXPECT_DOUBLE_EQ(s.p99_ms, exact.p99_ms);
  EXPECT_DOUBLE_EQ(s.max_ms, exact.max_ms);

  // A day at 60 Hz in miniature: 1e6 samples, 1 to 100 ms, spread evenly; the
  // nearest-rank percentile of 1 + 99 k/n is known.
  LatencySketch day;
  const int n = 1000000;
  double sum = 0;
  std::size_t bytes_at_10k = 0;
  for (int i = 0; i < n; ++i) {
    const double v = 1.0 + 99.0 * static_cast<double>((static_cast<long long>(i) * 7919) % n) / n;
    day.add(v);
    sum += v;
    if (i == 10000) bytes_at_10k = day.bytes();
  }
  const LatencyStats d = day.stats();
  EXPECT_EQ(d.count, static_cast<std::uint64_t>(n));
  EXPECT_NEAR(d.mean_ms, sum / n, 1e-9);
  EXPECT_NEAR(d.p50_ms, 1.0 + 99.0 * 0.5, 0.005 * 50.5);
  EXPECT_NEAR(d.p95_ms, 1.0 + 99.0 * 0.95, 0.005 * 95.05);
  EXPECT_NEAR(d.p99_ms, 1.0 + 99.0 * 0.99, 0.005 * 99.01);
  EXPECT_LE(d.max_ms, 100.0);
  EXPECT_GT(d.max_ms, 99.99);
  EXPECT_EQ(day.bytes(), bytes_at_10k);  // flat: no growth from 10k to 1M samples
  EXPECT_LT(day.bytes(), 32u * 1024u);
}

TEST(Executor, OnOneThreadNodeTimesAreBodiesAndSumToNoMoreThanTheWallTime) {
  // A fast source in front of slow nodes, 4 frames in flight: frames wait to
  // be let in. That wait is the source's queue wait, not its body time (it
  // was counted in the body: the source showed ~3 frames' work per frame).
  const std::string graph = R"(execution: {max_in_flight: 4, threads: 1}
nodes:
  - {id: source, type: scalar_source, params: {count: 200}}
  - {id: a, type: work, inputs: {in: source/value}, params: {micros: 300}}
  - {id: b, type: work, inputs: {in: a/out}, params: {micros: 300}}
)";
  const auto r = run_graph(graph);
  ASSERT_EQ(r.report.processed, 200u);
  double body_ms = 0;
  for (const auto& n : r.report.nodes) body_ms += n.latency.mean_ms * static_cast<double>(n.calls);
  EXPECT_LE(body_ms, r.report.wall_s * 1000.0);
  const auto& source = node_profile(r.report, "source");
  EXPECT_LT(source.latency.mean_ms, 0.1 * node_profile(r.report, "a").latency.mean_ms);
  EXPECT_GT(source.queue_wait.mean_ms, 0.3);  // ~3 frames of 0.6 ms ahead of it
}

TEST(Executor, ProfileJsonAndTable) {
  const auto r = run_graph(gated_graph(30));
  const std::string table = r.report.table();
  EXPECT_THAT(table, HasSubstr("frames 30"));
  EXPECT_THAT(table, HasSubstr("high/double"));
  EXPECT_THAT(table, HasSubstr("avoided"));
  const std::string json = r.report.json();
  EXPECT_THAT(json, HasSubstr("\"p99_ms\""));
  EXPECT_THAT(json, HasSubstr("\"queue_wait\""));
}

TEST(LatencyStats, NearestRankPercentiles) {
  std::vector<double> s;
  for (int i = 1; i <= 100; ++i) s.push_back(i);
  const auto st = LatencyStats::from_samples(s);
  EXPECT_EQ(st.count, 100u);
  EXPECT_DOUBLE_EQ(st.mean_ms, 50.5);
  EXPECT_DOUBLE_EQ(st.p50_ms, 50);
  EXPECT_DOUBLE_EQ(st.p95_ms, 95);
  EXPECT_DOUBLE_EQ(st.p99_ms, 99);
  EXPECT_DOUBLE_EQ(st.max_ms, 100);
  EXPECT_EQ(LatencyStats::from_samples({}).count, 0u);
}

// The gate is a switch container: a rule's evidence reaches the chosen branch
// (bound by name, not listed), and the branches' shared output is one gate
// output that holds whichever branch ran.
std::string evidence_graph(int frames) {
  return pattern_gate_graph(frames, R"(      high: {rule: scalar_band, params: {min: 0.5}, subgraph: modules/evidence.yaml}
      low:  {rule: scalar_band, params: {max: -0.5}, subgraph: modules/evidence.yaml}
)", R"(  - id: merged
    type: add
    inputs: {a: source/value, b: gate/result}
)");
}

TEST(Gate, RuleEvidenceReachesTheChosenBranchAndBranchOutputsMerge) {
  const int n = 60;
  const auto r = run_graph(evidence_graph(n), {"high/result", "low/result", "gate/result", "merged/sum"});
  ASSERT_EQ(r.records.size(), static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) {
    const double v = pattern(i);
    const auto& merged = r.values.at("gate/result")[i];
    if (i % 3 == 0) {  // high: [0.5, inf), inside = v - 0.5
      ASSERT_TRUE(merged.has_value()) << i;
      EXPECT_DOUBLE_EQ(*merged, v - 0.5);
      EXPECT_DOUBLE_EQ(*r.values.at("high/result")[i], v - 0.5);
      EXPECT_FALSE(r.values.at("low/result")[i].has_value());
      EXPECT_DOUBLE_EQ(*r.values.at("merged/sum")[i], v + (v - 0.5));
    } else if (i % 3 == 1) {  // low: (-inf, -0.5), inside = -0.5 - v
      ASSERT_TRUE(merged.has_value()) << i;
      EXPECT_DOUBLE_EQ(*merged, -0.5 - v);
      EXPECT_FALSE(r.values.at("high/result")[i].has_value());
      EXPECT_DOUBLE_EQ(*r.values.at("merged/sum")[i], v + (-0.5 - v));
    } else {  // none: no branch ran, the merged output is absent
      EXPECT_EQ(r.records[i].mode, "none");
      EXPECT_FALSE(merged.has_value()) << i;
      EXPECT_DOUBLE_EQ(*r.values.at("merged/sum")[i], v);
    }
  }
}

TEST(Gate, AMergedBranchOutputCannotFeedARequiredInput) {
  std::string yaml = evidence_graph(3);
  yaml.replace(yaml.find("{a: source/value, b: gate/result}"), 33, "{a: gate/result, b: source/value}");
  try {
    Graph::from_string(yaml, {}, GRASPFLOW_TEST_DATA_DIR);
    FAIL() << "expected a GraphError";
  } catch (const GraphError& e) {
    EXPECT_THAT(e.what(), HasSubstr("reads the merged branch output 'gate/result'"));
    EXPECT_THAT(e.what(), HasSubstr("OptionalInput"));
  }
}

TEST(Gate, BranchesMustAgreeOnTheTypeOfASharedOutput) {
  // The tabletop branch exports objects (Objects); a branch exporting a
  // PointCloud under the same name cannot be merged with it.
  const std::string yaml = R"(nodes:
  - {id: source, type: sim_source, params: {scene: configs/scenes/table_objects.yaml, frames: 2}}
  - {id: cloud, type: range_to_cloud, inputs: {depth: source/depth}}
  - {id: plane, type: ransac_plane, inputs: {cloud: cloud/cloud}}
  - id: gate
    type: mode_gate
    inputs: {plane: plane/plane, cloud: cloud/cloud}
    modes:
      tabletop: {subgraph: )" GRASPFLOW_SOURCE_DIR R"(/graphs/modes/tabletop.yaml}
      doorknob: {subgraph: modules/cloud_as_objects.yaml, inputs: {depth: source/depth}}
)";
  try {
    Graph::from_string(yaml, {}, GRASPFLOW_TEST_DATA_DIR);
    FAIL() << "expected a GraphError";
  } catch (const GraphError& e) {
    EXPECT_THAT(e.what(), HasSubstr("exports 'objects' as PointCloud, another mode as Objects"));
  }
}

// A port list is the Ports struct's members; two ports of one name are a
// contract error found at registration and reported where the type is used.
struct DuplicatePorts {
  Input<Scalar> first{"x", "one"};
  Input<Scalar> second{"x", "the same name again"};
  Output<Scalar> out{"out"};
};
class DuplicatePortsNode final : public Node, public WithPorts<DuplicatePorts> {
 public:
  using Params = NoParams;
  static NodeSpec spec() { return NodeSpec("test_duplicate_ports", "a broken contract"); }
  explicit DuplicatePortsNode(const Params&) {}
  void process(Context& ctx) override { ctx.put(kPorts.out, ctx.get(kPorts.first)); }
};
GRASPFLOW_REGISTER_NODE(DuplicatePortsNode);

TEST(Contract, PortsComeFromThePortsStructAndDuplicatesAreRegistrationErrors) {
  const NodeType* scale = Registry::instance().node("scale");
  ASSERT_NE(scale, nullptr);
  ASSERT_EQ(scale->spec.inputs().size(), 1u);
  EXPECT_EQ(scale->spec.inputs()[0].name, "in");
  ASSERT_EQ(scale->spec.outputs().size(), 1u);
  EXPECT_EQ(scale->spec.outputs()[0].name, "out");
  EXPECT_TRUE(scale->contract_errors.empty());
  const ModeType* band = Registry::instance().mode("scalar_band");
  ASSERT_NE(band, nullptr);
  ASSERT_EQ(band->spec.outputs().size(), 1u);
  EXPECT_EQ(band->spec.outputs()[0].name, "inside");

  const NodeType* dup = Registry::instance().node("test_duplicate_ports");
  ASSERT_NE(dup, nullptr);
  ASSERT_EQ(dup->contract_errors.size(), 1u);
  EXPECT_THAT(dup->contract_errors[0], HasSubstr("input port 'x' is declared twice"));
  try {
    Graph::from_string(R"(nodes:
  - {id: source, type: scalar_source, params: {count: 3}}
  - {id: dup, type: test_duplicate_ports, inputs: {x: source/value}}
)");
    FAIL() << "expected a GraphError";
  } catch (const GraphError& e) {
    EXPECT_THAT(e.what(), HasSubstr("<string>:3:"));
    EXPECT_THAT(e.what(), HasSubstr("'test_duplicate_ports' has a broken contract"));
  }
}

// State belongs to the run: a loaded graph runs again with fresh node state
// (the running sums restart; the source reads from the start again).
TEST(Graph, RunsAgainWithFreshState) {
  const int n = 45;
  Graph graph = Graph::from_string(gated_graph(n) + R"(  - id: total
    type: running_sum
    inputs: {in: source/value}
)", {}, GRASPFLOW_TEST_DATA_DIR);
  std::vector<std::vector<double>> sums(2);
  for (int run = 0; run < 2; ++run) {
    RunOptions options;
    options.on_frame_values = [&](const FrameRecord&, const FrameValues& v) {
      if (const Scalar* s = v.get<Scalar>("total/sum")) sums[run].push_back(s->value);
    };
    const RunReport report = graph.run(options);
    EXPECT_EQ(report.frames, static_cast<std::uint64_t>(n)) << run;
  }
  ASSERT_EQ(sums[0].size(), static_cast<std::size_t>(n));
  EXPECT_EQ(sums[0], sums[1]);
  double expected = 0;  // from 0 again in the second run, over every frame
  for (int i = 0; i < n; ++i) expected += pattern(i);
  EXPECT_DOUBLE_EQ(sums[1].back(), expected);
}

struct StatefulPorts {
  Input<Scalar> in{"in"};
  Output<Scalar> out{"out"};
};
class UnlimitedStatefulNode final : public Node, public WithPorts<StatefulPorts> {
 public:
  using Params = NoParams;
  static NodeSpec spec() {
    return NodeSpec("test_unlimited_stateful", "declares state but runs frames in parallel")
        .state("a counter")
        .concurrency(Concurrency::kUnlimited);
  }
  explicit UnlimitedStatefulNode(const Params&) {}
  void process(Context& ctx) override { ctx.put(kPorts.out, ctx.share(kPorts.in)); }
};
GRASPFLOW_REGISTER_NODE(UnlimitedStatefulNode);

TEST(Contract, ANodeWithStateMustBeSerial) {
  const NodeType* t = Registry::instance().node("test_unlimited_stateful");
  ASSERT_NE(t, nullptr);
  ASSERT_EQ(t->contract_errors.size(), 1u);
  EXPECT_THAT(t->contract_errors[0], HasSubstr("a node with state must be serial"));
  const NodeType* gravity = Registry::instance().node("gravity");
  ASSERT_NE(gravity, nullptr);
  EXPECT_FALSE(gravity->spec.state_doc().empty());
  EXPECT_TRUE(gravity->contract_errors.empty());
}

}  // namespace
}  // namespace graspflow::test
