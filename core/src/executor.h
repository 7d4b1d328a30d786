// Runs a compiled graph once (see executor.cc).
#pragma once

#include "compiled.h"
#include "graspflow/graph.h"

namespace graspflow::detail {

RunReport execute(CompiledGraph& graph, const RunOptions& options, ExecutionSettings execution);

}  // namespace graspflow::detail
