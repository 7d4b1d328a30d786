// `--set NODE.PARAM=VALUE` on the demo graph: parsing and applying arbitrary
// overrides (one per input line) must end in a graph or a clear error.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>

#include "fuzz_common.h"
#include "graspflow/graph.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  graspflow::fuzz::init_builtins();
  std::istringstream lines(std::string(reinterpret_cast<const char*>(data), size));
  graspflow::LoadOptions options;
  std::string line;
  try {
    while (std::getline(lines, line)) options.overrides.push_back(graspflow::Override::parse(line));
  } catch (const std::invalid_argument&) {
    return 0;
  }
  try {
    graspflow::Graph::load(std::string(GRASPFLOW_SOURCE_DIR) + "/graphs/demo.yaml", options);
  } catch (const graspflow::GraphError&) {
  }
  return 0;
}
