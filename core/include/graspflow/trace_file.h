// A Chrome trace streamed into its file while a graph runs, so memory stays
// flat however long the run (RunOptions::on_span). `graspflow run --trace`.
//
//   graspflow::TraceFile trace("out/trace.json", graph);
//   graspflow::RunOptions options;
//   options.on_span = trace.on_span();
//   graph.run(options);
//   trace.finish();   // the document ends and replaces the file in one step
#pragma once

#include <functional>
#include <string>

#include "graspflow/graph.h"
#include "graspflow/output_file.h"
#include "graspflow/profile.h"

namespace graspflow {

class TraceFile {
 public:
  /// Opens the temporary file (OutputFile) and writes the tracks: "frames",
  /// then one per node of `graph`. Throws std::runtime_error with the reason.
  TraceFile(const std::string& path, const Graph& graph);
  /// For RunOptions::on_span; valid while this object lives. After a failed
  /// write no more spans are written and finish() throws that failure.
  std::function<void(const TraceSpan&)> on_span();
  /// Ends the document and moves it into place. Throws the first write error.
  void finish();

 private:
  OutputFile out_;
  std::string error_;
};

}  // namespace graspflow
