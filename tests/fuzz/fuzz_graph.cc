// Graph files: the loader, its modules and validation, on arbitrary bytes.
// The input is split at the first "\n---module---\n": the part after it is
// written as module.yaml beside the graph, so `subgraph:`/`module:` entries
// naming it are followed. Plug-ins are off (a graph file's `plugins:` runs code).
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_common.h"
#include "graspflow/graph.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  graspflow::fuzz::init_builtins();
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::string sep = "\n---module---\n";
  const auto cut = input.find(sep);
  const std::string graph = input.substr(0, cut);
  graspflow::fuzz::write_scratch("module.yaml", cut == std::string::npos ? "" : input.substr(cut + sep.size()));
  try {
    graspflow::Graph::from_string(graph, {}, graspflow::fuzz::scratch().string());
  } catch (const graspflow::GraphError&) {
  }
  return 0;
}
