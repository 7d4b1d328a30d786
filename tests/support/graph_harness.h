// Graph-level test helpers: load a YAML string, run it, collect every
// frame's record and chosen values, assert on them.
#pragma once

#include <gtest/gtest.h>

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "builtin/builtin.h"
#include "support/test_nodes.h"
#include "graspflow/graph.h"

namespace graspflow::test {

// Keeps the built-in node library linked into every test binary.
inline const char* const kBuiltinNodes = graspflow::nodes::builtin_library();
inline const char* const kTestNodes = graspflow::test::test_nodes_library();

/// True when some diagnostic's message contains `text`.
inline bool any_message(const std::vector<Diagnostic>& diags, const std::string& text) {
  for (const auto& d : diags)
    if (d.message.find(text) != std::string::npos) return true;
  return false;
}

struct RunResult {
  std::vector<FrameRecord> records;  ///< in the order the framework delivered them
  /// values[ref][i]: the Scalar at "node/port" for records[i], nullopt if absent
  std::map<std::string, std::vector<std::optional<double>>> values;
  RunReport report;

  std::size_t count(Outcome o) const {
    std::size_t n = 0;
    for (const auto& r : records) n += r.outcome == o;
    return n;
  }
  std::vector<std::string> modes() const {
    std::vector<std::string> out;
    for (const auto& r : records) out.push_back(r.mode);
    return out;
  }
};

/// Loads `yaml` (paths relative to tests/data) and runs it, reading the Scalar
/// outputs named in `watch` ("node/port") on every frame.
inline RunResult run_graph(const std::string& yaml, const std::vector<std::string>& watch = {},
                           RunOptions options = {}, const LoadOptions& load = {}) {
  RunResult result;
  Graph graph = Graph::from_string(yaml, load, GRASPFLOW_TEST_DATA_DIR);
  options.on_frame_values = [&](const FrameRecord& r, const FrameValues& v) {
    result.records.push_back(r);
    for (const auto& ref : watch) {
      const Scalar* s = v.get<Scalar>(ref);
      result.values[ref].push_back(s ? std::optional<double>(s->value) : std::nullopt);
    }
  };
  result.report = graph.run(options);
  return result;
}

/// The diagnostics of an invalid graph (fails the test when it is valid).
inline std::vector<Diagnostic> diagnostics_of(const std::string& yaml, const LoadOptions& load = {}) {
  try {
    Graph::from_string(yaml, load, GRASPFLOW_TEST_DATA_DIR);
  } catch (const GraphError& e) {
    return e.diagnostics();
  }
  ADD_FAILURE() << "graph was expected to be invalid:\n" << yaml;
  return {};
}

inline const NodeProfile& node_profile(const RunReport& report, const std::string& id) {
  for (const auto& n : report.nodes)
    if (n.id == id) return n;
  throw std::invalid_argument("no node " + id + " in the report");
}

}  // namespace graspflow::test
