#include "builtin/result_sinks.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>

#include "graspflow/registry.h"

namespace graspflow::sinks {

namespace {
nlohmann::ordered_json finite_or_null(double v) {
  return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr);
}
nlohmann::ordered_json vec(const Vec3& v) {
  return {finite_or_null(v[0]), finite_or_null(v[1]), finite_or_null(v[2])};
}
}  // namespace

std::string format_result_line(const FrameRecord& r, const Scalar* value,
                               const PlaneEstimate* plane, const Objects* objects) {
  // Keys are emitted in the documented order (ordered_json keeps insertion order).
  nlohmann::ordered_json j;
  j["frame"] = r.frame;
  j["stamp"] = r.stamp;
  j["mode"] = r.mode;
  j["outcome"] = to_string(r.outcome);
  j["confidence"] = r.confidence;
  if (plane != nullptr && plane->found) {
    j["plane"] = {{"normal", vec(plane->normal)}, {"d", finite_or_null(plane->d)},
                  {"inliers", plane->inliers}, {"outliers", plane->outliers},
                  {"orientation", to_string(plane->orientation)},
                  {"span", {finite_or_null(plane->span[0]), finite_or_null(plane->span[1])}},
                  {"curvature", finite_or_null(plane->curvature)},
                  {"band", finite_or_null(plane->band)}};
  } else {
    j["plane"] = nullptr;
  }
  j["objects"] = nlohmann::ordered_json::array();
  if (objects != nullptr) {
    for (const auto& o : objects->objects) {
      nlohmann::ordered_json obj;
      obj["centroid"] = vec(o.centroid);
      obj["axes"] = {vec(o.axes[0]), vec(o.axes[1]), vec(o.axes[2])};
      obj["extent"] = vec(o.extent);
      obj["points"] = o.points;
      obj["grasp"] = {vec(o.grasp[0]), vec(o.grasp[1])};
      if (o.track >= 0) obj["id"] = o.track;  // stable across frames (track_objects)
      j["objects"].push_back(std::move(obj));
    }
  }
  if (objects != nullptr && objects->target >= 0) j["target"] = objects->target;
  else j["target"] = nullptr;
  j["latency_ms"] = std::round(r.latency_ms * 1000.0) / 1000.0;
  // The decision on this frame alone, before the gate's switching policy.
  j["raw_mode"] = r.raw_mode;
  j["raw_confidence"] = r.raw_confidence;
  // The target from the hand's approach (track_objects), and how sure.
  if (objects != nullptr && objects->target >= 0 && objects->target_confidence >= 0)
    j["target_confidence"] = std::round(objects->target_confidence * 1000.0) / 1000.0;
  if (!r.failed_node.empty()) j["failed_node"] = r.failed_node;
  if (!r.error.empty()) j["error"] = r.error;
  if (value != nullptr) {
    if (std::isfinite(value->value)) j["value"] = value->value;
    else j["value"] = nullptr;
  }
  return j.dump();
}

LoadOptions::TypeOverride jsonl_output(const std::string& path) {
  YAML::Emitter quoted;
  quoted << YAML::DoubleQuoted << path;
  LoadOptions::TypeOverride o;
  o.type = "jsonl_sink";
  o.param = "path";
  o.value_yaml = quoted.c_str();
  o.origin = "--output";
  o.single = true;
  o.fallback = LoadOptions::ExtraSink{"output", "jsonl_sink", "{path: " + o.value_yaml + "}"};
  return o;
}

void JsonlSinkNode::Params::visit(ParamVisitor& v) {
  v.field("path", path, "output file (JSON Lines, one line per frame); parent dirs are created");
  v.field("flush_each_frame", flush_each_frame,
          "flush after every line and write in place (for tail -f); otherwise the stream goes to a "
          "temporary file that replaces `path` when the run ends, so a failed run keeps the old file");
}

NodeSpec JsonlSinkNode::spec() {
  return NodeSpec("jsonl_sink",
                  "Writes the result stream: one JSON line per frame, in frame order, for "
                  "every outcome (docs/formats.md §2). `graspflow run --output` sets its path.")
      .writes_files()
      .state("the open output file")
      .example(R"(- id: results
  type: jsonl_sink
  inputs: {value: source/value}
  params: {path: results.jsonl})");
}

// Nothing is written here: building a graph (validate, dot, a run that fails
// to load) must not touch the file system. OutputFile only looks at the place;
// start() creates the folders and checks, with a file of its own, that it is
// writable, before the first frame.
JsonlSinkNode::JsonlSinkNode(const Params& p) : params_(p), out_(params_.path, params_.flush_each_frame) {}

void JsonlSinkNode::start() { out_.prepare(); }

void JsonlSinkNode::consume(const FrameRecord& record, Context& ctx) {
  if (closed_) throw std::runtime_error("jsonl_sink: file already closed");
  out_.write(format_result_line(record, ctx.get_if(kPorts.value), ctx.get_if(kPorts.plane),
                                ctx.get_if(kPorts.objects)) +
             "\n");
  if (params_.flush_each_frame) out_.flush();
}

void JsonlSinkNode::close() {
  if (closed_) return;
  closed_ = true;
  out_.commit();  // a run without frames leaves an empty file
}
GRASPFLOW_REGISTER_NODE(JsonlSinkNode);

void ConsoleSinkNode::Params::visit(ParamVisitor& v) {
  v.field("interval_s", interval_s, "seconds between lines", Limits::range(0.01, 3600));
}

NodeSpec ConsoleSinkNode::spec() {
  return NodeSpec("console_sink", "Logs fps, frames per mode and drops once per interval.")
      .state("frame counts since the last line")
      .example(R"(- id: console
  type: console_sink)");
}

// Rates are measured from the start of the run, not from the first frame
// (a one-frame run read 8732 fps).
void ConsoleSinkNode::start() { start_ = last_ = std::chrono::steady_clock::now(); }

void ConsoleSinkNode::consume(const FrameRecord& record, Context&) {
  const auto now = std::chrono::steady_clock::now();
  if (frames_ == 0 && start_ == std::chrono::steady_clock::time_point{}) start_ = last_ = now;
  ++frames_;
  ++since_last_;
  if (record.outcome == Outcome::kDropped) ++dropped_;  // dropped: no mode was decided
  else ++per_mode_[record.mode];
  if (record.outcome == Outcome::kFailed) ++failed_;
  const double since = std::chrono::duration<double>(now - last_).count();
  if (since >= params_.interval_s) {
    print(since);
    last_ = now;
    since_last_ = 0;
  }
}

void ConsoleSinkNode::print(double seconds) {
  std::string modes;
  for (const auto& [mode, n] : per_mode_) modes += " " + mode + "=" + std::to_string(n);
  spdlog::info("{:.1f} fps | frames {} |{} | dropped {} failed {}",
               seconds > 0 ? static_cast<double>(since_last_) / seconds : 0.0, frames_, modes,
               dropped_, failed_);
}

void ConsoleSinkNode::close() {
  if (frames_ == 0) return;
  const double total =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  since_last_ = frames_;
  print(total);
}
GRASPFLOW_REGISTER_NODE(ConsoleSinkNode);

}  // namespace graspflow::sinks
