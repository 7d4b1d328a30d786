// What a run measured: per node and per mode latency, queue wait, drops,
// failures and the work the gate avoided; printable, JSON, Chrome trace.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace graspflow {

struct LatencyStats {
  std::uint64_t count = 0;
  double mean_ms = 0, p50_ms = 0, p95_ms = 0, p99_ms = 0, max_ms = 0;
  /// Exact (nearest-rank percentiles).
  static LatencyStats from_samples(std::vector<double> samples_ms);
};

/// A latency series in bounded memory, for runs of any length: the first
/// kExact samples are kept and summarised exactly; past them the series is a
/// histogram of log-spaced bins 1 % wide (0.1 us to 1000 s; 18 KB), so a
/// percentile is within 0.5 % of the exact one. Count, mean and max stay exact.
class LatencySketch {
 public:
  static constexpr std::size_t kExact = 2048;
  void add(double ms);
  LatencyStats stats() const;
  std::uint64_t count() const { return count_; }
  /// Heap bytes held (bounded whatever the count).
  std::size_t bytes() const;

 private:
  std::vector<double> exact_;
  std::vector<std::uint64_t> bins_;  ///< empty until the exact samples overflow
  std::uint64_t count_ = 0;
  double sum_ = 0, max_ = 0, min_ = 0;
  void bin(double ms);
};

struct NodeProfile {
  std::string id;
  std::string type;
  std::string mode;  ///< mode branch the node belongs to, "" when always active
  bool sink = false;  ///< a sink: its failures are lost output
  std::uint64_t calls = 0;        ///< body invocations
  std::uint64_t failures = 0;     ///< invocations that threw
  std::uint64_t skipped = 0;      ///< not run because an upstream node failed
  std::uint64_t not_invoked = 0;  ///< frames where the gate routed elsewhere (work avoided)
  LatencyStats latency;           ///< body time
  LatencyStats queue_wait;        ///< inputs ready -> body started
};

struct ModeProfile {
  std::string name;                ///< a mode, or "none"
  std::uint64_t frames = 0;        ///< frames the gate sent here
  std::uint64_t invocations = 0;   ///< bodies of gated nodes (downstream of the gate) run
  std::uint64_t avoided = 0;       ///< gated nodes not run for these frames (work avoided)
  LatencyStats frame_latency;      ///< end-to-end latency of those frames
};

struct TraceSpan {
  int track = 0;  ///< node index + 1; 0 is the frame track
  std::uint64_t frame = 0;
  double start_us = 0;
  double dur_us = 0;
  std::string name;
  /// The frame track's span only: where its flow arrow starts (the source's
  /// step: track and start) and ends (the step that finished last); track -1: none.
  int flow_from_track = -1, flow_to_track = -1;
  double flow_from_us = 0, flow_to_us = 0;
};

struct RunReport {
  std::uint64_t frames = 0, processed = 0, gated = 0, dropped = 0, failed = 0;
  /// The source failed so many times in a row that the run stopped pulling:
  /// whatever came after was never read.
  bool source_gave_up = false;
  double wall_s = 0;
  double fps = 0;
  int threads = 0;
  std::string policy;
  int max_in_flight = 0;
  LatencyStats frame_latency;
  std::vector<NodeProfile> nodes;
  std::vector<ModeProfile> modes;
  std::vector<std::string> tracks;  ///< track names, index = TraceSpan::track
  std::vector<TraceSpan> spans;     ///< filled when RunOptions::trace

  /// Fixed-width table as `graspflow run` prints it.
  std::string table() const;
  /// The same numbers as JSON (`--profile FILE.json`).
  std::string json() const;
  /// Chrome trace-event JSON (`--trace FILE.json`), one track per node:
  /// trace_prologue(tracks), then ",", trace_event(span) per span, then
  /// trace_epilogue() (how a streamed trace is written, RunOptions::on_span).
  std::string trace_json() const;
  static std::string trace_prologue(const std::vector<std::string>& tracks);
  /// The tracks of a graph's trace: "frames", then one per node id.
  static std::vector<std::string> trace_tracks(std::vector<std::string> node_ids);
  /// A node's span: one complete event. The frame track's: an async
  /// begin/end pair keyed by the frame number (frames in flight overlap) and
  /// a flow arrow from its source step to its last step (several events,
  /// comma-separated).
  static std::string trace_event(const TraceSpan& span);
  static std::string trace_epilogue();
};

}  // namespace graspflow
