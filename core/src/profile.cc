#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "graspflow/profile.h"

namespace graspflow {

LatencyStats LatencyStats::from_samples(std::vector<double> s) {
  LatencyStats out;
  out.count = s.size();
  if (s.empty()) return out;
  std::sort(s.begin(), s.end());
  double sum = 0;
  for (double v : s) sum += v;
  out.mean_ms = sum / static_cast<double>(s.size());
  // Nearest-rank percentile.
  auto pct = [&](double p) {
    const auto rank = static_cast<std::size_t>(std::ceil(p * static_cast<double>(s.size())));
    return s[std::clamp<std::size_t>(rank, 1, s.size()) - 1];
  };
  out.p50_ms = pct(0.50);
  out.p95_ms = pct(0.95);
  out.p99_ms = pct(0.99);
  out.max_ms = s.back();
  return out;
}

namespace {
constexpr double kSketchLo = 1e-4;  ///< ms: 0.1 us; below it, the first bin
constexpr double kSketchRatio = 1.01;
const double kLogRatio = std::log(kSketchRatio);
const std::size_t kSketchBins =
    static_cast<std::size_t>(std::ceil(std::log(1e6 / kSketchLo) / std::log(kSketchRatio))) + 1;
}  // namespace

void LatencySketch::bin(double ms) {
  const double v = std::max(ms, kSketchLo);
  const auto i = static_cast<std::size_t>(std::log(v / kSketchLo) / kLogRatio);
  ++bins_[std::min(i, kSketchBins - 1)];
}

void LatencySketch::add(double ms) {
  if (!(ms == ms)) return;  // NaN: not a time
  min_ = count_ == 0 ? ms : std::min(min_, ms);
  max_ = count_ == 0 ? ms : std::max(max_, ms);
  ++count_;
  sum_ += ms;
  if (bins_.empty()) {
    if (exact_.size() < kExact) {
      exact_.push_back(ms);
      return;
    }
    bins_.assign(kSketchBins, 0);
    for (double e : exact_) bin(e);
    std::vector<double>().swap(exact_);
  }
  bin(ms);
}

LatencyStats LatencySketch::stats() const {
  if (bins_.empty()) return LatencyStats::from_samples(exact_);
  LatencyStats out;
  out.count = count_;
  out.mean_ms = sum_ / static_cast<double>(count_);
  out.max_ms = max_;
  // Nearest rank, as from_samples: the bin holding the rank-th sample, at its
  // geometric middle (within half a bin, 0.5 %), inside the exact min and max.
  auto pct = [&](double p) {
    const auto rank = std::clamp<std::uint64_t>(
        static_cast<std::uint64_t>(std::ceil(p * static_cast<double>(count_))), 1, count_);
    std::uint64_t seen = 0;
    for (std::size_t i = 0; i < bins_.size(); ++i) {
      seen += bins_[i];
      if (seen >= rank) {
        const double mid = kSketchLo * std::pow(kSketchRatio, static_cast<double>(i) + 0.5);
        return std::clamp(mid, min_, max_);
      }
    }
    return max_;
  };
  out.p50_ms = pct(0.50);
  out.p95_ms = pct(0.95);
  out.p99_ms = pct(0.99);
  return out;
}

std::size_t LatencySketch::bytes() const {
  return exact_.capacity() * sizeof(double) + bins_.capacity() * sizeof(std::uint64_t);
}

std::string RunReport::table() const {
  std::string out = fmt::format(
      "frames {}  processed {}  gated {}  dropped {}  failed {}  |  {:.3f} s  {:.1f} frames/s  "
      "|  {} threads, policy {}, max_in_flight {}\n",
      frames, processed, gated, dropped, failed, wall_s, fps, threads, policy, max_in_flight);
  out += fmt::format("frame latency ms: mean {:.3f}  p50 {:.3f}  p95 {:.3f}  p99 {:.3f}  max {:.3f}\n\n",
                     frame_latency.mean_ms, frame_latency.p50_ms, frame_latency.p95_ms,
                     frame_latency.p99_ms, frame_latency.max_ms);
  std::size_t w = 4;
  for (const auto& n : nodes) w = std::max(w, n.id.size());
  out += fmt::format("{:<{}}  {:<12} {:>7} {:>6} {:>6} {:>8} {:>9} {:>9} {:>9} {:>9} {:>9} {:>9}\n",
                     "node", w, "mode", "calls", "fail", "skip", "avoided", "mean ms", "p50 ms",
                     "p95 ms", "p99 ms", "max ms", "wait ms");
  // "avoided": frames on which the gate routed elsewhere, so the node did no work.
  for (const auto& n : nodes) {
    out += fmt::format(
        "{:<{}}  {:<12} {:>7} {:>6} {:>6} {:>8} {:>9.4f} {:>9.4f} {:>9.4f} {:>9.4f} {:>9.4f} "
        "{:>9.4f}\n",
        n.id, w, n.mode.empty() ? "-" : n.mode, n.calls, n.failures, n.skipped, n.not_invoked,
        n.latency.mean_ms, n.latency.p50_ms, n.latency.p95_ms, n.latency.p99_ms,
        n.latency.max_ms, n.queue_wait.mean_ms);
  }
  if (!modes.empty()) {
    out += fmt::format("\n{:<12} {:>7} {:>12} {:>12} {:>11} {:>11}\n", "mode", "frames",
                       "invocations", "avoided", "mean ms", "p95 ms");
    for (const auto& m : modes)
      out += fmt::format("{:<12} {:>7} {:>12} {:>12} {:>11.4f} {:>11.4f}\n", m.name, m.frames,
                         m.invocations, m.avoided, m.frame_latency.mean_ms,
                         m.frame_latency.p95_ms);
  }
  return out;
}

namespace {
nlohmann::json stats_json(const LatencyStats& s) {
  return {{"count", s.count}, {"mean_ms", s.mean_ms}, {"p50_ms", s.p50_ms},
          {"p95_ms", s.p95_ms}, {"p99_ms", s.p99_ms}, {"max_ms", s.max_ms}};
}
}  // namespace

std::string RunReport::json() const {
  nlohmann::json j;
  j["frames"] = frames;
  j["outcomes"] = {{"processed", processed}, {"gated", gated}, {"dropped", dropped},
                   {"failed", failed}};
  j["wall_s"] = wall_s;
  j["fps"] = fps;
  j["threads"] = threads;
  j["policy"] = policy;
  j["max_in_flight"] = max_in_flight;
  j["frame_latency"] = stats_json(frame_latency);
  j["nodes"] = nlohmann::json::array();
  for (const auto& n : nodes)
    j["nodes"].push_back({{"id", n.id}, {"type", n.type}, {"mode", n.mode}, {"calls", n.calls},
                          {"failures", n.failures}, {"skipped", n.skipped},
                          {"not_invoked", n.not_invoked}, {"latency", stats_json(n.latency)},
                          {"queue_wait", stats_json(n.queue_wait)}});
  j["modes"] = nlohmann::json::array();
  for (const auto& m : modes)
    j["modes"].push_back({{"name", m.name}, {"frames", m.frames}, {"invocations", m.invocations},
                          {"avoided", m.avoided}, {"frame_latency", stats_json(m.frame_latency)}});
  return j.dump(2);
}

std::string RunReport::trace_prologue(const std::vector<std::string>& tracks) {
  std::string out = R"({"displayTimeUnit":"ms","traceEvents":[)";
  for (std::size_t t = 0; t < tracks.size(); ++t) {
    const nlohmann::json name = {{"name", "thread_name"}, {"ph", "M"}, {"pid", 1}, {"tid", t},
                                 {"args", {{"name", tracks[t]}}}};
    const nlohmann::json order = {{"name", "thread_sort_index"}, {"ph", "M"}, {"pid", 1},
                                  {"tid", t}, {"args", {{"sort_index", t}}}};
    out += (t == 0 ? "" : ",") + name.dump() + "," + order.dump();
  }
  return out;
}

std::vector<std::string> RunReport::trace_tracks(std::vector<std::string> node_ids) {
  node_ids.insert(node_ids.begin(), "frames");
  return node_ids;
}

std::string RunReport::trace_event(const TraceSpan& s) {
  if (s.track != 0) {
    const nlohmann::json e = {{"name", s.name}, {"cat", "node"}, {"ph", "X"}, {"pid", 1}, {"tid", s.track},
                              {"ts", s.start_us}, {"dur", s.dur_us}, {"args", {{"frame", s.frame}}}};
    return e.dump();
  }
  // Frames overlap in time (several in flight), which complete events on one
  // track cannot show: an async begin/end pair per frame, keyed by its
  // number, which a viewer lays out on rows of their own. And a flow arrow
  // from the frame's source step to its last step.
  const nlohmann::json b = {{"name", s.name}, {"cat", "frame"}, {"ph", "b"}, {"id", s.frame}, {"pid", 1},
                            {"tid", 0}, {"ts", s.start_us}, {"args", {{"frame", s.frame}}}};
  const nlohmann::json e = {{"name", s.name}, {"cat", "frame"}, {"ph", "e"}, {"id", s.frame},
                            {"pid", 1}, {"tid", 0}, {"ts", s.start_us + s.dur_us}};
  std::string out = b.dump() + "," + e.dump();
  if (s.flow_from_track >= 0 && s.flow_to_track >= 0) {
    const nlohmann::json fs = {{"name", "frame"}, {"cat", "flow"}, {"ph", "s"}, {"id", s.frame}, {"pid", 1},
                               {"tid", s.flow_from_track}, {"ts", s.flow_from_us}};
    const nlohmann::json ff = {{"name", "frame"}, {"cat", "flow"}, {"ph", "f"}, {"bp", "e"}, {"id", s.frame},
                               {"pid", 1}, {"tid", s.flow_to_track}, {"ts", s.flow_to_us}};
    out += "," + fs.dump() + "," + ff.dump();
  }
  return out;
}

std::string RunReport::trace_epilogue() { return "]}\n"; }

std::string RunReport::trace_json() const {
  std::string out = trace_prologue(tracks);
  for (const auto& s : spans) out += "," + trace_event(s);
  return out + trace_epilogue();
}

}  // namespace graspflow
