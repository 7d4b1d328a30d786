#include "graspflow/trace_file.h"

#include <stdexcept>

namespace graspflow {

TraceFile::TraceFile(const std::string& path, const Graph& graph) : out_(path) {
  out_.open();
  out_.write(RunReport::trace_prologue(RunReport::trace_tracks(graph.node_ids())));
}

std::function<void(const TraceSpan&)> TraceFile::on_span() {
  return [this](const TraceSpan& span) {
    if (!error_.empty()) return;
    try {
      out_.write("," + RunReport::trace_event(span) + "\n");
    } catch (const std::exception& e) {
      error_ = e.what();
    }
  };
}

void TraceFile::finish() {
  if (!error_.empty()) throw std::runtime_error(error_);
  out_.write(RunReport::trace_epilogue());
  out_.commit();
}

}  // namespace graspflow
