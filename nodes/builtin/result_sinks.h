// Sinks: the JSONL result stream (docs/formats.md §2) and a once-a-second console line.
//
// Example config:
//   - id: results
//     type: jsonl_sink
//     params: {path: out/results.jsonl}
//   - id: console
//     type: console_sink
#pragma once

#include <chrono>
#include <cstdio>
#include <map>
#include <memory>
#include <string>

#include "graspflow/graph.h"
#include "graspflow/node.h"
#include "graspflow/output_file.h"
#include "messages/messages.h"

namespace graspflow::sinks {

/// What `--output PATH` means: every jsonl_sink of the graph writes to PATH,
/// or, when the graph has none, one is added (id "output").
LoadOptions::TypeOverride jsonl_output(const std::string& path);

/// One result line (without newline) in the fixed docs/formats.md §2 shape. `plane`
/// and `objects` may be null (written as null / [] / target null); `value`
/// (optional) is written as the extra field "value".
std::string format_result_line(const FrameRecord& record, const Scalar* value,
                               const PlaneEstimate* plane = nullptr,
                               const Objects* objects = nullptr);

/// Ports of JsonlSinkNode.
struct JsonlSinkPorts {
  OptionalInput<Scalar> value{"value", "optional: written as field \"value\""};
  OptionalInput<PlaneEstimate> plane{"plane", "optional: the \"plane\" field"};
  OptionalInput<Objects> objects{"objects", "optional: \"objects\" and \"target\""};
};
class JsonlSinkNode final : public SinkNode, public WithPorts<JsonlSinkPorts> {
 public:
  struct Params {
    std::string path = "results.jsonl";
    bool flush_each_frame = false;
    void visit(ParamVisitor& v);
  };
  static NodeSpec spec();
  explicit JsonlSinkNode(const Params& p);
  void consume(const FrameRecord& record, Context& ctx) override;
  void start() override;
  void close() override;

 private:
  Params params_;
  /// Replaces `path` when the run ends (never closed: the run did not finish,
  /// the old file stays); in place with flush_each_frame.
  OutputFile out_;
  bool closed_ = false;
};

/// Logs fps, frames per mode and drops at most once per interval.
class ConsoleSinkNode final : public SinkNode, public WithPorts<NoPorts> {
 public:
  struct Params {
    double interval_s = 1.0;
    void visit(ParamVisitor& v);
  };
  static NodeSpec spec();
  explicit ConsoleSinkNode(const Params& p) : params_(p) {}
  void start() override;
  void consume(const FrameRecord& record, Context& ctx) override;
  void close() override;

 private:
  void print(double seconds);
  Params params_;
  std::chrono::steady_clock::time_point start_{}, last_{};
  std::uint64_t frames_ = 0, since_last_ = 0, dropped_ = 0, failed_ = 0;
  std::map<std::string, std::uint64_t> per_mode_;
};

}  // namespace graspflow::sinks
