// The out-of-tree example plug-in (examples/plugin), built against the
// installed package, loaded through `plugins:`: its node type and mode rule
// register, and frames are routed to its mode.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>

#include "graspflow/registry.h"
#include "support/command.h"
#include "support/graph_harness.h"

namespace graspflow::test {
namespace {

using ::testing::HasSubstr;

const std::string kGraph = std::string(R"(plugins: [)") + GRASPFLOW_EXAMPLE_PLUGIN + R"(]
nodes:
  - {id: source, type: scalar_source, params: {values: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9]}}
  - id: gate
    type: mode_gate
    inputs: {value: source/value}
    modes:
      even: {rule: parity, params: {remainder: 0}}
      odd: {rule: parity, params: {remainder: 1}, subgraph: )" + GRASPFLOW_EXAMPLE_DIR +
                           R"(/graphs/odd.yaml, inputs: {value: source/value}}
)";

TEST(ExamplePlugin, RegistersItsTypesAndRoutesFramesToItsMode) {
  const auto r = run_graph(kGraph, {"odd/result"});
  ASSERT_NE(Registry::instance().node("clamp"), nullptr);
  ASSERT_NE(Registry::instance().mode("parity"), nullptr);
  EXPECT_EQ(Registry::instance().node("clamp")->origin.find("libgraspflow_example_plugin"),
            Registry::instance().node("clamp")->origin.size() -
                std::string("libgraspflow_example_plugin.so").size());
  ASSERT_EQ(r.records.size(), 10u);
  for (int i = 0; i < 10; ++i) {
    EXPECT_EQ(r.records[i].mode, i % 2 ? "odd" : "even") << i;
    EXPECT_EQ(r.records[i].outcome, Outcome::kProcessed);
    if (i % 2) {
      EXPECT_DOUBLE_EQ(*r.values.at("odd/result")[i], std::min(i, 5));
    } else {
      EXPECT_FALSE(r.values.at("odd/result")[i].has_value());
    }
  }
  EXPECT_EQ(node_profile(r.report, "odd/clamp").calls, 5u);
  EXPECT_EQ(node_profile(r.report, "odd/clamp").not_invoked, 5u);
}

TEST(ExamplePlugin, ItsParametersAreValidatedLikeBuiltIns) {
  const auto d = diagnostics_of(std::string(R"(plugins: [)") + GRASPFLOW_EXAMPLE_PLUGIN + R"(]
nodes:
  - {id: source, type: scalar_source}
  - {id: c, type: clamp, inputs: {in: source/value}, params: {low: 1}}
)");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_THAT(d[0].message, HasSubstr("unknown parameter 'low' (did you mean 'lo'?)"));
}

TEST(ExamplePlugin, CliListsPluginTypes) {
  const CommandResult r =
      run_command(std::string(GRASPFLOW_CLI) + " nodes clamp --plugin " + GRASPFLOW_EXAMPLE_PLUGIN);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const std::string& out = r.output;
  EXPECT_THAT(out, HasSubstr("clamp  [process, unlimited, from "));
}

// A graph from someone else can be checked without running its code:
// --no-plugins refuses the graph's plugins: (at its line) and --plugin alike.
TEST(ExamplePlugin, NoPluginsValidatesAGraphWithoutLoadingItsCode) {
  const std::string dir = ::testing::TempDir();
  const std::string graph = dir + "/graspflow_plugin_graph.yaml";
  {
    std::FILE* f = std::fopen(graph.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs(kGraph.c_str(), f);
    std::fclose(f);
  }
  const CommandResult v = run_command(std::string(GRASPFLOW_CLI) + " --no-plugins validate " + graph);
  EXPECT_EQ(v.exit_code, 2) << v.output;
  EXPECT_THAT(v.output, HasSubstr(graph + ":1:"));
  EXPECT_THAT(v.output, HasSubstr("not loaded: plug-ins are disabled (--no-plugins)"));
  const CommandResult n =
      run_command(std::string(GRASPFLOW_CLI) + " --no-plugins nodes clamp --plugin " + GRASPFLOW_EXAMPLE_PLUGIN);
  EXPECT_EQ(n.exit_code, 2) << n.output;
  EXPECT_THAT(n.output, HasSubstr("plug-ins are disabled"));
  EXPECT_EQ(run_command(std::string(GRASPFLOW_CLI) + " validate " + graph).exit_code, 0);  // allowed by default
}

}  // namespace
}  // namespace graspflow::test
