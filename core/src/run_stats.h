// Per-run statistics: per node and per mode calls, failures, skips, work the
// gate avoided, latency and queue-wait samples, trace spans; the run report.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "compiled.h"
#include "graspflow/profile.h"

namespace graspflow::detail {

/// Per-run aggregation, touched only by the serial finisher.
/// Every series is a LatencySketch: memory stays flat however long the run.
struct RunSamples {
  std::vector<LatencySketch> latency, wait;
  std::vector<NodeProfile> nodes;
  std::vector<ModeProfile> modes;
  std::vector<LatencySketch> mode_latency;
  LatencySketch frame_latency;
  RunReport report;
};


/// Touched only by the executor's serial finisher (one frame at a time).
class RunStats {
 public:
  /// `on_span` set: trace spans go there as they are made instead of into the
  /// report (a streamed trace: memory flat).
  RunStats(const CompiledGraph& g, const ExecutionSettings& exec, int threads, bool trace,
           std::function<void(const TraceSpan&)> on_span, std::int64_t t0_ns)
      : g_(g), exec_(exec), trace_(trace || on_span), on_span_(std::move(on_span)), t0_(t0_ns) {
    const std::size_t count = g_.nodes.size();
    samples_.latency.assign(count, {});
    samples_.wait.assign(count, {});
    samples_.nodes.resize(count);
    for (std::size_t n = 0; n < count; ++n) {
      samples_.nodes[n].id = g_.nodes[n].id;
      samples_.nodes[n].type = g_.nodes[n].type;
      samples_.nodes[n].mode = g_.nodes[n].branch;
      samples_.nodes[n].sink = g_.nodes[n].spec->kind() == NodeKind::kSink;
    }
    const int choices = g_.gate >= 0 ? g_.choices : 0;
    samples_.modes.resize(choices);
    samples_.mode_latency.assign(choices, {});
    for (int c = 0; c < choices; ++c) samples_.modes[c].name = g_.choice_name(c);
    samples_.report.threads = threads;
    samples_.report.policy = exec_.policy == Policy::kBlock ? "block" : "latest";
    samples_.report.max_in_flight = exec_.max_in_flight;
    std::vector<std::string> ids;
    for (const auto& n : g_.nodes) ids.push_back(n.id);
    samples_.report.tracks = RunReport::trace_tracks(std::move(ids));
  }

  void add(const FrameState& frame, const FrameRecord& r) {
    const FrameState* t = &frame;
    RunReport& rep = samples_.report;
    ++rep.frames;
    switch (r.outcome) {
      case Outcome::kProcessed: ++rep.processed; break;
      case Outcome::kGated: ++rep.gated; break;
      case Outcome::kDropped: ++rep.dropped; break;
      case Outcome::kFailed: ++rep.failed; break;
    }
    if (r.outcome == Outcome::kDropped) return;
    samples_.frame_latency.add(r.latency_ms);
    const int c = t->choice < 0 ? g_.num_modes() : t->choice;
    // The frame's flow arrow: from its source step to the step that ended last.
    int flow_from = -1, flow_to = -1;
    double flow_from_us = 0, flow_to_us = 0;
    std::int64_t last_end = -1;
    for (std::size_t n = 0; n < g_.nodes.size(); ++n) {
      const detail::NodeTiming& tm = t->timings[n];
      NodeProfile& p = samples_.nodes[n];
      const detail::RtNode& node = g_.nodes[n];
      if (tm.state == RunState::kNotRun) {
        if (g_.gate >= 0 && node.gated && !node.active[c]) ++p.not_invoked;
        continue;
      }
      if (tm.state == RunState::kSkipped) {
        ++p.skipped;
        continue;
      }
      ++p.calls;
      if (tm.state == RunState::kFailed) ++p.failures;
      const double start_us = static_cast<double>(tm.start_ns - t0_) * 1e-3;
      if (static_cast<int>(n) == g_.source) flow_from = static_cast<int>(n) + 1, flow_from_us = start_us;
      if (tm.end_ns > last_end) last_end = tm.end_ns, flow_to = static_cast<int>(n) + 1, flow_to_us = start_us;
      samples_.latency[n].add(static_cast<double>(tm.end_ns - tm.start_ns) * 1e-6);
      // Waiting is reported apart from the body: for the source, its frame
      // waiting to be let in (backpressure); for the others, inputs ready to
      // body started (a frame's inputs from the source are ready on admission).
      if (static_cast<int>(n) == g_.source) {
        if (t->admitted_ns > 0) samples_.wait[n].add(static_cast<double>(t->admitted_ns - tm.end_ns) * 1e-6);
      } else if (node.kind() != NodeKind::kSink) {
        std::int64_t ready = 0;
        for (const detail::Edge& e : node.preds)
          ready = std::max(ready, e.pred == g_.source ? t->admitted_ns : t->timings[e.pred].end_ns);
        if (ready > 0) samples_.wait[n].add(static_cast<double>(tm.start_ns - ready) * 1e-6);
      }
      if (trace_)
        span({static_cast<int>(n) + 1, t->seq, start_us, static_cast<double>(tm.end_ns - tm.start_ns) * 1e-3,
              node.id});
    }
    if (trace_) {
      TraceSpan f{0, t->seq, static_cast<double>(t->created_ns - t0_) * 1e-3,
                  static_cast<double>(t->done_ns - t->created_ns) * 1e-3,
                  "frame " + std::to_string(t->seq) + " " + r.mode};
      if (flow_from >= 0 && flow_to != flow_from) {
        f.flow_from_track = flow_from, f.flow_from_us = flow_from_us;
        f.flow_to_track = flow_to, f.flow_to_us = flow_to_us;
      }
      span(std::move(f));
    }
    if (g_.gate >= 0) {
      ModeProfile& m = samples_.modes[c];
      ++m.frames;
      for (int n : g_.gated_nodes) {
        const RunState s = t->timings[n].state;
        if (s == RunState::kRan || s == RunState::kFailed) ++m.invocations;
      }
      m.avoided += static_cast<std::uint64_t>(g_.gated_nodes.size()) -
                   static_cast<std::uint64_t>(g_.active_count[c]);
      samples_.mode_latency[c].add(r.latency_ms);
    }
  }

  RunReport finish() {
    RunReport rep = std::move(samples_.report);
    rep.wall_s = static_cast<double>(now_ns() - t0_) * 1e-9;
    rep.fps = rep.wall_s > 0 ? static_cast<double>(rep.frames - rep.dropped) / rep.wall_s : 0;
    rep.frame_latency = samples_.frame_latency.stats();
    for (std::size_t n = 0; n < samples_.nodes.size(); ++n) {
      samples_.nodes[n].latency = samples_.latency[n].stats();
      samples_.nodes[n].queue_wait = samples_.wait[n].stats();
    }
    rep.nodes = std::move(samples_.nodes);
    for (std::size_t c = 0; c < samples_.modes.size(); ++c)
      samples_.modes[c].frame_latency = samples_.mode_latency[c].stats();
    rep.modes = std::move(samples_.modes);
    return rep;
  }

  /// A sink that failed to close.
  void sink_close_failed(int node) { ++samples_.nodes[node].failures; }

 private:
  void span(TraceSpan s) {
    if (on_span_)
      on_span_(s);
    else
      samples_.report.spans.push_back(std::move(s));
  }

  const CompiledGraph& g_;
  ExecutionSettings exec_;
  bool trace_;
  std::function<void(const TraceSpan&)> on_span_;
  std::int64_t t0_;
  RunSamples samples_;
};

}  // namespace graspflow::detail
