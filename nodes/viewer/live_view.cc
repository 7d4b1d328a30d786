#include "viewer/live_view.h"

#include <chrono>
#include <cmath>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "builtin/overlay_sink.h"
#include "io/png16.h"
#include "viewer/foxglove_server.h"

namespace graspflow::viewer {

namespace {

enum Channel : std::size_t { kOverlay = 0, kFrame = 1, kLatency = 2 };

double wall_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string base64(const std::string& in) {
  static constexpr char kTable[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const std::uint32_t v = (static_cast<std::uint8_t>(in[i]) << 16) | (static_cast<std::uint8_t>(in[i + 1]) << 8) |
                            static_cast<std::uint8_t>(in[i + 2]);
    out += kTable[(v >> 18) & 63];
    out += kTable[(v >> 12) & 63];
    out += kTable[(v >> 6) & 63];
    out += kTable[v & 63];
  }
  if (i < in.size()) {
    const bool two = i + 1 < in.size();
    const std::uint32_t v = (static_cast<std::uint8_t>(in[i]) << 16) |
                            (two ? static_cast<std::uint8_t>(in[i + 1]) << 8 : 0);
    out += kTable[(v >> 18) & 63];
    out += kTable[(v >> 12) & 63];
    out += two ? kTable[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

nlohmann::json stamp_json(double stamp) {
  const double s = std::max(0.0, stamp);
  const auto sec = static_cast<std::uint64_t>(std::floor(s));
  const auto nsec = static_cast<std::uint64_t>(std::llround((s - static_cast<double>(sec)) * 1e9));
  return {{"sec", sec}, {"nsec", std::min<std::uint64_t>(nsec, 999999999)}};
}

std::uint64_t stamp_ns(double stamp) { return static_cast<std::uint64_t>(std::llround(std::max(0.0, stamp) * 1e9)); }

const char* outcome_name(Outcome o) {
  switch (o) {
    case Outcome::kProcessed: return "processed";
    case Outcome::kGated: return "gated";
    case Outcome::kDropped: return "dropped";
    case Outcome::kFailed: return "failed";
  }
  return "?";
}

// JSON Schemas of the channels (Foxglove shows the fields by them).
constexpr const char* kCompressedImageSchema = R"({"type":"object","properties":{
"timestamp":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},
"frame_id":{"type":"string"},"data":{"type":"string","contentEncoding":"base64"},"format":{"type":"string"}}})";
constexpr const char* kFrameSchema = R"({"type":"object","properties":{
"timestamp":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},
"frame":{"type":"integer"},"stamp":{"type":"number"},"mode":{"type":"string"},"confidence":{"type":"number"},
"raw_mode":{"type":"string"},"raw_confidence":{"type":"number"},"outcome":{"type":"string"},
"objects":{"type":"integer"},"target":{"type":"integer"},"latency_ms":{"type":"number"},
"frames":{"type":"integer"},"dropped":{"type":"integer"},"failed":{"type":"integer"},"fps":{"type":"number"}}})";
constexpr const char* kLatencySchema = R"({"type":"object","properties":{
"timestamp":{"type":"object","properties":{"sec":{"type":"integer"},"nsec":{"type":"integer"}}},
"frame":{"type":"integer"},"nodes":{"type":"array","items":{"type":"object","properties":{
"id":{"type":"string"},"last_ms":{"type":"number"},"mean_ms":{"type":"number"}}}}}})";

}  // namespace

LiveViewer::LiveViewer(const LiveViewOptions& options, const std::vector<std::string>& node_ids)
    : options_(options), tracks_(RunReport::trace_tracks(node_ids)) {
  if (!(options.max_fps > 0)) throw std::runtime_error("viewer: max_fps must be > 0");
  FoxgloveServerOptions so;
  so.address = options.address;
  so.port = options.port;
  so.page_html = viewer_page();
  server_ = std::make_unique<FoxgloveServer>(
      so, std::vector<FoxgloveChannel>{
              {"/graspflow/overlay", "json", "foxglove.CompressedImage", kCompressedImageSchema, "jsonschema"},
              {"/graspflow/frame", "json", "graspflow.Frame", kFrameSchema, "jsonschema"},
              {"/graspflow/latency", "json", "graspflow.NodeLatency", kLatencySchema, "jsonschema"}});
  last_ms_.assign(tracks_.size(), 0.0);
  mean_ms_.assign(tracks_.size(), 0.0);
  span_count_.assign(tracks_.size(), 0);
  drawer_ = std::thread([this] { draw_loop(); });
}

LiveViewer::~LiveViewer() {
  {
    std::lock_guard lock(pending_mutex_);
    stopping_ = true;
  }
  pending_cv_.notify_all();
  if (drawer_.joinable()) drawer_.join();
  spdlog::info("viewer: sent {} overlays, {} frames, {} latency updates; skipped for clients behind: {} / {} / {}",
               server_->sent(kOverlay), server_->sent(kFrame), server_->sent(kLatency), server_->skipped(kOverlay),
               server_->skipped(kFrame), server_->skipped(kLatency));
  server_.reset();
}

int LiveViewer::port() const { return server_->port(); }
std::string LiveViewer::url() const { return "http://" + options_.address + ":" + std::to_string(port()) + "/"; }
std::size_t LiveViewer::clients() const { return server_->clients(); }
std::uint64_t LiveViewer::overlays_sent() const { return server_->sent(kOverlay); }

bool LiveViewer::wait_for_subscriber(const std::atomic<bool>& stop, double timeout_s) const {
  const double until = wall_s() + timeout_s;
  while (server_->subscribers(kFrame) == 0) {
    if (stop.load() || wall_s() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

void LiveViewer::on_span(const TraceSpan& span) {
  if (span.track <= 0 || static_cast<std::size_t>(span.track) >= tracks_.size()) return;
  const double ms = span.dur_us / 1000.0;
  std::lock_guard lock(latency_mutex_);
  const auto t = static_cast<std::size_t>(span.track);
  last_ms_[t] = ms;
  // A running mean over the last ~30 calls.
  mean_ms_[t] = span_count_[t] == 0 ? ms : mean_ms_[t] + (ms - mean_ms_[t]) / 30.0;
  ++span_count_[t];
}

template <class T>
const T* LiveViewer::value(const FrameValues& values, ValueRef which) {
  const std::string& ref = which == kCloudRef ? options_.cloud : which == kPlaneRef ? options_.plane : options_.objects;
  if (ref.empty() || absent_[which]) return nullptr;
  try {
    return values.get<T>(ref);
  } catch (const std::exception& e) {
    // Not in this graph: left out from now on (once, not an exception a frame).
    absent_[which] = true;
    spdlog::info("viewer: {} ({}): left out", ref, e.what());
    return nullptr;
  }
}

void LiveViewer::on_frame(const FrameRecord& record, const FrameValues& values) {
  const double now = wall_s();
  if (first_stamp_wall_ < 0) first_stamp_wall_ = now;
  ++frames_;
  if (record.outcome == Outcome::kDropped) ++dropped_;
  if (record.outcome == Outcome::kFailed) ++failed_;
  const bool want_frame = server_->subscribers(kFrame) > 0, want_overlay = server_->subscribers(kOverlay) > 0;
  const Objects* objects = want_frame || want_overlay ? value<Objects>(values, kObjectsRef) : nullptr;
  if (want_frame) {
    const double elapsed = now - first_stamp_wall_;
    nlohmann::json j = {{"timestamp", stamp_json(record.stamp)},
                        {"frame", record.frame},
                        {"stamp", record.stamp},
                        {"mode", record.mode},
                        {"confidence", record.confidence},
                        {"raw_mode", record.raw_mode},
                        {"raw_confidence", record.raw_confidence},
                        {"outcome", outcome_name(record.outcome)},
                        {"objects", objects ? objects->objects.size() : 0},
                        {"target", objects ? objects->target : -1},
                        {"latency_ms", record.latency_ms},
                        {"frames", frames_},
                        {"dropped", dropped_},
                        {"failed", failed_},
                        {"fps", elapsed > 0 ? static_cast<double>(frames_ - 1) / elapsed : 0.0}};
    server_->publish(kFrame, stamp_ns(record.stamp), j.dump());
  }
  // The images and the latency chart go out at most max_fps times a second.
  // Each send moves the next one period on (not from now), with a quarter
  // period of slack: frames that arrive a little early (a 60 Hz source under
  // a 30/s cap) are not pushed to the next-but-one, and the long-run rate
  // stays at most max_fps.
  const double period = 1.0 / options_.max_fps;
  if (now < next_overlay_wall_ - 0.25 * period) return;
  next_overlay_wall_ = now - next_overlay_wall_ < period ? next_overlay_wall_ + period : now + period;
  if (server_->subscribers(kLatency) > 0) {
    nlohmann::json nodes = nlohmann::json::array();
    {
      std::lock_guard lock(latency_mutex_);
      for (std::size_t t = 1; t < tracks_.size(); ++t)
        nodes.push_back({{"id", tracks_[t]}, {"last_ms", last_ms_[t]}, {"mean_ms", mean_ms_[t]}});
    }
    server_->publish(kLatency, stamp_ns(record.stamp),
                     nlohmann::json{{"timestamp", stamp_json(record.stamp)}, {"frame", record.frame}, {"nodes", nodes}}
                         .dump());
  }
  if (!want_overlay) return;
  const PointCloud* cloud = value<PointCloud>(values, kCloudRef);
  if (cloud == nullptr) return;  // a dropped or failed frame: the last image stays
  Pending p;
  p.record = record;
  p.cloud = *cloud;
  if (const PlaneEstimate* plane = value<PlaneEstimate>(values, kPlaneRef)) p.plane = *plane;
  if (objects) p.objects = *objects;
  {
    std::lock_guard lock(pending_mutex_);
    pending_ = std::move(p);  // replaces one not drawn yet: the latest wins
  }
  pending_cv_.notify_one();
}

void LiveViewer::draw_loop() {
  for (;;) {
    Pending p;
    {
      std::unique_lock lock(pending_mutex_);
      pending_cv_.wait(lock, [&] { return stopping_ || pending_.has_value(); });
      if (!pending_) return;  // stopping, and the last frame handed over is drawn
      p = std::move(*pending_);
      pending_.reset();
    }
    try {
      const PointCloud& cloud = *p.cloud;
      // About 320 px wide and no caption (the page and /graspflow/frame say
      // the frame, mode and confidence): a third of the pixels of the
      // overlay_png sink's, so drawing and encoding stay a small share of a core.
      const int scale = options_.scale > 0 ? options_.scale
                                           : std::max(1, static_cast<int>(std::lround(320.0 / std::max(1, cloud.width))));
      const sinks::RgbImage img = sinks::draw_overlay(cloud, p.plane ? &*p.plane : nullptr,
                                                      p.objects ? &*p.objects : nullptr, scale, nullptr);
      const std::string png = sources::encode_png_rgb(img.width, img.height, img.rgb, 1);
      nlohmann::json j = {{"timestamp", stamp_json(p.record.stamp)},
                          {"frame_id", "camera"},
                          {"format", "png"},
                          {"data", base64(png)}};
      server_->publish(kOverlay, stamp_ns(p.record.stamp), j.dump());
    } catch (const std::exception& e) {
      spdlog::warn("viewer: frame {} not drawn: {}", p.record.frame, e.what());
    }
  }
}

}  // namespace graspflow::viewer
