// One test per validation error: its message, its node and its location.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "support/graph_harness.h"
#include "support/temp_path.h"

namespace graspflow::test {
namespace {

using ::testing::HasSubstr;

void expect_at(const Diagnostic& d, int line, int column) {
  EXPECT_EQ(d.where.line, line) << d.format();
  EXPECT_EQ(d.where.column, column) << d.format();
  EXPECT_THAT(d.where.file, HasSubstr("<string>"));
}

TEST(Validation, ValidGraphHasNoDiagnostics) {
  EXPECT_NO_THROW(Graph::from_string(R"(nodes:
  - {id: source, type: scalar_source}
  - {id: scale, type: scale, inputs: {in: source/value}}
)"));
}

TEST(Validation, YamlSyntaxError) {
  const auto d = diagnostics_of("nodes:\n  - id: [unclosed\n");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_THAT(d[0].message, HasSubstr("YAML syntax error"));
  EXPECT_GT(d[0].where.line, 0);
}

TEST(Validation, UnknownNodeTypeSuggestsTheClosest) {
  const auto d = diagnostics_of(R"(nodes:
  - {id: source, type: scalar_source}
  - id: s
    type: scael
    inputs: {in: source/value}
)");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].node, "s");
  EXPECT_THAT(d[0].message, HasSubstr("unknown node type 'scael'"));
  EXPECT_THAT(d[0].message, HasSubstr("did you mean 'scale'?"));
  expect_at(d[0], 4, 11);
}

TEST(Validation, UnknownParameterListsValidKeys) {
  const auto d = diagnostics_of(R"(nodes:
  - {id: source, type: scalar_source}
  - id: s
    type: scale
    inputs: {in: source/value}
    params:
      facter: 2
)");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].node, "s");
  EXPECT_THAT(d[0].message, HasSubstr("unknown parameter 'facter' (did you mean 'factor'?)"));
  EXPECT_THAT(d[0].message, HasSubstr("valid parameters: factor, offset"));
  expect_at(d[0], 7, 15);
}

// YAML keeps the last of two equal keys without a word: a graph that says
// count twice must not silently run with the second.
TEST(Validation, DuplicateParameterKeysAreErrorsAndIntegersAreDecimal) {
  const auto d = diagnostics_of(R"(nodes:
  - {id: source, type: scalar_source, params: {count: 3, count: 50}}
)");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].node, "source");
  EXPECT_THAT(d[0].message, HasSubstr("duplicate key 'count' (first at "));
  EXPECT_THAT(d[0].message, HasSubstr(":2:48)"));
  expect_at(d[0], 2, 58);
  // "010" is ten (YAML 1.2), not octal eight.
  const auto r = run_graph(R"(nodes:
  - {id: source, type: scalar_source, params: {count: 010}}
)");
  EXPECT_EQ(r.records.size(), 10u);
}

TEST(Validation, WrongParameterType) {
  const auto d = diagnostics_of(R"(nodes:
  - id: source
    type: scalar_source
    params: {count: many}
)");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_THAT(d[0].message, HasSubstr("parameter 'count' expects int64, got 'many'"));
  expect_at(d[0], 4, 21);
}

TEST(Validation, SequenceWhereScalarExpected) {
  const auto d = diagnostics_of(R"(nodes:
  - {id: source, type: scalar_source, params: {noise_std: [1, 2]}}
)");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_THAT(d[0].message, HasSubstr("expects double, got a sequence"));
}

TEST(Validation, ParameterOutOfRange) {
  const auto d = diagnostics_of(R"(nodes:
  - id: source
    type: scalar_source
    params: {noise_std: -1.0}
)");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_THAT(d[0].message, HasSubstr("parameter 'noise_std': -1 is out of range >= 0"));
  expect_at(d[0], 4, 25);
}

TEST(Validation, ExecutionChoiceMustBeListed) {
  const auto d = diagnostics_of(R"(execution: {policy: lastest}
nodes:
  - {id: source, type: scalar_source}
)");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_THAT(d[0].message, HasSubstr("'lastest' is not one of {block, latest}"));
  EXPECT_THAT(d[0].message, HasSubstr("did you mean 'latest'?"));
  expect_at(d[0], 1, 21);
}

TEST(Validation, UnknownNodeKey) {
  const auto d = diagnostics_of(R"(nodes:
  - {id: source, type: scalar_source, parms: {count: 1}}
)");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_THAT(d[0].message, HasSubstr("unknown key 'parms' in node entry (did you mean 'params'?)"));
  expect_at(d[0], 2, 39);
}

TEST(Validation, UnknownInputPort) {
  const auto d = diagnostics_of(R"(nodes:
  - {id: source, type: scalar_source}
  - id: s
    type: scale
    inputs: {input: source/value}
)");
  // The misnamed port is reported, and so is the required port left unconnected.
  ASSERT_EQ(d.size(), 2u);
  EXPECT_THAT(d[0].message, HasSubstr("node type 'scale' has no input 'input'"));
  EXPECT_THAT(d[0].message, HasSubstr("inputs: in (Scalar)"));
  expect_at(d[0], 5, 14);
  EXPECT_THAT(d[1].message, HasSubstr("required input 'in' (Scalar) is not connected"));
}

TEST(Validation, UnknownOutputPort) {
  const auto d = diagnostics_of(R"(nodes:
  - {id: source, type: scalar_source}
  - {id: s, type: scale, inputs: {in: source/valeu}}
)");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_THAT(d[0].message,
              HasSubstr("node 'source' (scalar_source) has no output 'valeu' (did you mean "
                        "'value'?); outputs: value"));
  expect_at(d[0], 3, 35);
}

TEST(Validation, UnknownProducerNode) {
  const auto d = diagnostics_of(R"(nodes:
  - {id: source, type: scalar_source}
  - {id: s, type: scale, inputs: {in: sorce/value}}
)");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_THAT(d[0].message, HasSubstr("unknown node 'sorce' (did you mean 'source'?)"));
}

TEST(Validation, ReferenceWithoutPort) {
  const auto d = diagnostics_of(R"(nodes:
  - {id: source, type: scalar_source}
  - {id: s, type: scale, inputs: {in: source}}
)");
  ASSERT_GE(d.size(), 1u);
  EXPECT_THAT(d[0].message, HasSubstr("must be written 'node/port'"));
}

TEST(Validation, PortTypeMismatch) {
  const auto d = diagnostics_of(R"(nodes:
  - {id: source, type: scalar_source}
  - id: gate
    type: mode_gate
    inputs: {value: source/value}
    modes: {up: {rule: scalar_band, params: {min: 0}}}
  - {id: s, type: scale, inputs: {in: gate/up}}
)");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].node, "s");
  EXPECT_THAT(d[0].message,
              HasSubstr("type mismatch: input 'in' takes Scalar, but 'gate/up' produces "
                        "GateDecision"));
}

TEST(Validation, UnconnectedRequiredInput) {
  const auto d = diagnostics_of(R"(nodes:
  - {id: source, type: scalar_source}
  - {id: sum, type: add, inputs: {b: source/value}}
)");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].node, "sum");
  EXPECT_THAT(d[0].message, HasSubstr("required input 'a' (Scalar) is not connected"));
  expect_at(d[0], 3, 5);
}

TEST(Validation, DuplicateId) {
  const auto d = diagnostics_of(R"(nodes:
  - {id: source, type: scalar_source}
  - {id: s, type: scale, inputs: {in: source/value}}
  - {id: s, type: scale, inputs: {in: source/value}}
)");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_THAT(d[0].message, HasSubstr("duplicate node id 's'"));
  expect_at(d[0], 4, 10);
}

TEST(Validation, ASecondGateIsAnErrorWhateverItsModes) {
  // The second gate has more modes than the first: building its modes used
  // to index the first gate's mode tables past their end (found by
  // fuzz_graph; tests/data/fuzz/fuzz_graph/second_gate_modes.yaml).
  const auto d = diagnostics_of(R"(nodes:
  - {id: source, type: scalar_source}
  - id: gate
    type: mode_gate
    inputs: {value: source/value}
    modes:
      high: {rule: scalar_band, params: {min: 0.5}}
  - id: gate2
    type: mode_gate
    inputs: {value: source/value}
    modes:
      a: {rule: scalar_band, params: {min: 0.5}}
      b: {rule: scalar_band, params: {max: 0.5}}
      c: {rule: scalar_band, params: {max: 0.1}}
)");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_THAT(d[0].message, HasSubstr("a second mode_gate; a graph has at most one (first: 'gate')"));
  EXPECT_EQ(d[0].node, "gate2");
  expect_at(d[0], 8, 5);
}

TEST(Validation, AnOptionalModuleInputMayStayUnboundForOptionalPortsOnly) {
  // "Scalar?": bound, the module adds it; unbound, add's optional b is unconnected.
  const auto bound = run_graph(R"(nodes:
  - {id: source, type: scalar_source, params: {values: [1, 2]}}
  - {id: m, module: modules/optional_input.yaml, inputs: {value: source/value, extra: source/value}}
)", {"m/result"});
  EXPECT_DOUBLE_EQ(*bound.values.at("m/result")[1], 4.0);
  const auto unbound = run_graph(R"(nodes:
  - {id: source, type: scalar_source, params: {values: [1, 2]}}
  - {id: m, module: modules/optional_input.yaml, inputs: {value: source/value}}
)", {"m/result"});
  EXPECT_DOUBLE_EQ(*unbound.values.at("m/result")[1], 2.0);
  const auto d = diagnostics_of(R"(nodes:
  - {id: source, type: scalar_source}
  - {id: m, module: modules/optional_required.yaml, inputs: {value: source/value}}
)");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].node, "m/sum");
  EXPECT_THAT(d[0].message,
              HasSubstr("required input 'a' reads $extra, an optional input of its subgraph that is not bound"));
}

TEST(Validation, Cycle) {
  const auto d = diagnostics_of(R"(nodes:
  - {id: source, type: scalar_source}
  - {id: a, type: add, inputs: {a: source/value, b: c/out}}
  - {id: b, type: scale, inputs: {in: a/sum}}
  - {id: c, type: scale, inputs: {in: b/out}}
)");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_THAT(d[0].message, HasSubstr("cycle: "));
  for (const char* id : {"a", "b", "c"}) EXPECT_THAT(d[0].message, HasSubstr(id));
}

TEST(Validation, MissingSubgraphFile) {
  const auto d = diagnostics_of(R"(nodes:
  - {id: source, type: scalar_source}
  - id: sub
    module: no_such_module.yaml
    inputs: {value: source/value}
)");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].node, "sub");
  EXPECT_THAT(d[0].message, HasSubstr("subgraph file 'no_such_module.yaml' not found"));
  expect_at(d[0], 4, 13);
}

// A module path the file system cannot look at (a component longer than a
// file name may be; found by fuzz_graph) is the same clear error, not an
// uncaught filesystem_error.
TEST(Validation, SubgraphPathTooLongIsAnErrorNotACrash) {
  const auto d = diagnostics_of("nodes:\n  - {id: source, type: scalar_source}\n  - id: sub\n    module: " +
                                std::string(400, 'R') + ".yaml\n    inputs: {value: source/value}\n");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].node, "sub");
  EXPECT_THAT(d[0].message, HasSubstr("not found"));
  EXPECT_THAT(d[0].message, HasSubstr("File name too long"));
}

// An include bomb: each of 19 small files includes the next one twice, which
// would expand to 2^18 nodes. Loading stops at the limit with an error that
// says why, instead of running for minutes.
TEST(Validation, SubgraphsThatMultiplyStopAtTheNodeLimit) {
  const std::filesystem::path dir = temp_path("graspflow_include_bomb");
  std::filesystem::create_directories(dir);
  const int depth = 19;
  for (int k = 0; k < depth; ++k) {
    std::ofstream f(dir / ("m" + std::to_string(k) + ".yaml"));
    f << "inputs: {value: Scalar}\noutputs: {result: " << (k + 1 < depth ? "a/result" : "x/out") << "}\nnodes:\n";
    if (k + 1 < depth) {
      for (const char* id : {"a", "b"})
        f << "  - {id: " << id << ", module: m" << k + 1 << ".yaml, inputs: {value: $value}}\n";
    } else {
      f << "  - {id: x, type: scale, inputs: {in: $value}}\n";
    }
  }
  const auto d = diagnostics_of("nodes:\n  - {id: source, type: scalar_source}\n"
                                "  - {id: bomb, module: " + (dir / "m0.yaml").string() +
                                ", inputs: {value: source/value}}\n");
  ASSERT_FALSE(d.empty());
  EXPECT_THAT(d[0].message, HasSubstr("the graph expands to more than 10000 nodes and subgraph instances"));
  // Nesting deeper than 32 is refused too (a chain of 40, each once).
  for (int k = 0; k < 40; ++k) {
    std::ofstream f(dir / ("c" + std::to_string(k) + ".yaml"));
    f << "inputs: {value: Scalar}\nnodes:\n";
    if (k + 1 < 40) f << "  - {id: a, module: c" << k + 1 << ".yaml, inputs: {value: $value}}\n";
    else f << "  - {id: x, type: scale, inputs: {in: $value}}\n";
  }
  const auto deep = diagnostics_of("nodes:\n  - {id: source, type: scalar_source}\n"
                                   "  - {id: chain, module: " + (dir / "c0.yaml").string() +
                                   ", inputs: {value: source/value}}\n");
  ASSERT_FALSE(deep.empty());
  EXPECT_THAT(deep[0].message, HasSubstr("subgraphs nest more than 32 deep"));
}

TEST(Validation, APluginThatRegistersNothingIsAnError) {
  const auto d = diagnostics_of(std::string("plugins: [") + GRASPFLOW_EMPTY_PLUGIN +
                                "]\nnodes:\n  - {id: source, type: scalar_source}\n");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_THAT(d[0].message, HasSubstr("registered no node type and no mode rule"));
  EXPECT_THAT(d[0].message, HasSubstr("libgraspflow_empty_plugin.so"));
  // Loading it again (a second graph in the same process) says so again.
  EXPECT_THROW(load_plugin(GRASPFLOW_EMPTY_PLUGIN), std::runtime_error);
}

TEST(Validation, MissingPluginFile) {
  const auto d = diagnostics_of(R"(plugins: [libnot_there.so]
nodes:
  - {id: source, type: scalar_source}
)");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_THAT(d[0].message, HasSubstr("plug-in file not found"));
  expect_at(d[0], 1, 11);
}

TEST(Validation, CorruptPluginFile) {
  const auto d = diagnostics_of(R"(plugins: [not_a_library.so]
nodes:
  - {id: source, type: scalar_source}
)");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_THAT(d[0].message, HasSubstr("cannot load plug-in"));
}

TEST(Validation, ModuleInputNotBoundAndUnknownBinding) {
  const auto d = diagnostics_of(R"(nodes:
  - {id: source, type: scalar_source}
  - id: sub
    module: modules/double.yaml
    inputs: {valu: source/value}
)");
  ASSERT_EQ(d.size(), 2u);
  EXPECT_THAT(d[0].message, HasSubstr("has no input 'valu'; its inputs: value"));
  EXPECT_THAT(d[1].message, HasSubstr("subgraph input 'value' (Scalar) is not bound"));
}

TEST(Validation, ModuleInputTypeMismatch) {
  const auto d = diagnostics_of(R"(nodes:
  - {id: source, type: scalar_source}
  - id: gate
    type: mode_gate
    inputs: {value: source/value}
    modes: {up: {rule: scalar_band}}
  - id: sub
    module: modules/double.yaml
    inputs: {value: gate/up}
)");
  // Reported where the module is bound, and where the inner node reads it.
  ASSERT_EQ(d.size(), 2u);
  EXPECT_TRUE(any_message(d, "subgraph input 'value' is declared Scalar, but 'gate/up' "
                             "produces GateDecision"));
  EXPECT_TRUE(any_message(d, "input 'in' takes Scalar, but 'gate/up' produces GateDecision"));
}

TEST(Validation, NoSourceAndTwoSources) {
  auto d = diagnostics_of(R"(nodes:
  - {id: s, type: console_sink}
)");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_THAT(d[0].message, HasSubstr("no source node"));
  d = diagnostics_of(R"(nodes:
  - {id: a, type: scalar_source}
  - {id: b, type: scalar_source}
)");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].node, "b");
  EXPECT_THAT(d[0].message, HasSubstr("a second source node"));
}

TEST(Validation, UnknownModeRule) {
  const auto d = diagnostics_of(R"(nodes:
  - {id: source, type: scalar_source}
  - id: gate
    type: mode_gate
    inputs: {value: source/value}
    modes:
      up: {rule: scalar_bnd}
)");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_THAT(d[0].message, HasSubstr("mode 'up': unknown mode rule 'scalar_bnd' (did you mean "
                                      "'scalar_band'?)"));
  expect_at(d[0], 7, 7);
}

TEST(Validation, ModeRuleParameterError) {
  const auto d = diagnostics_of(R"(nodes:
  - {id: source, type: scalar_source}
  - id: gate
    type: mode_gate
    inputs: {value: source/value}
    modes:
      up: {rule: scalar_band, params: {softness: -2}}
)");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].node, "gate mode up");
  EXPECT_THAT(d[0].message, HasSubstr("parameter 'softness': -2 is out of range >= 0"));
}

TEST(Validation, NodeThatCanNeverRun) {
  // 'cross' belongs to mode 'b' but requires the output of mode 'a'.
  const auto d = diagnostics_of(R"(nodes:
  - {id: source, type: scalar_source}
  - id: gate
    type: mode_gate
    inputs: {value: source/value}
    modes:
      a: {rule: scalar_band, params: {min: 0}, subgraph: modules/double.yaml,
          inputs: {value: source/value}}
      b: {rule: scalar_band, params: {max: 0}, subgraph: modules/cross.yaml,
          inputs: {value: a/result}}
)");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].node, "b/cross");
  EXPECT_THAT(d[0].message, HasSubstr("node never runs: it belongs to mode 'b'"));
  EXPECT_THAT(d[0].message, HasSubstr("comes from 'a/double' (mode 'a')"));
}

TEST(Validation, EveryErrorIsReportedNotOnlyTheFirst) {
  const auto d = diagnostics_of(R"(nodes:
  - {id: source, type: scalar_source, params: {count: -5}}
  - {id: a, type: scael, inputs: {in: source/value}}
  - {id: b, type: scale, inputs: {in: source/value}, params: {factor: x}}
  - {id: b, type: scale, inputs: {in: source/value}}
)");
  EXPECT_EQ(d.size(), 4u);
}

TEST(Validation, BadOverrides) {
  const std::string graph = R"(nodes:
  - {id: source, type: scalar_source}
  - {id: scale, type: scale, inputs: {in: source/value}}
)";
  LoadOptions load;
  load.overrides = {Override::parse("scael.factor=2"), Override::parse("scale.factor=abc"),
                    Override::parse("scale.gain=2")};
  const auto d = diagnostics_of(graph, load);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_THAT(d[0].message, HasSubstr("no node 'scael' in the graph (did you mean 'scale'?)"));
  EXPECT_EQ(d[0].where.file, "--set scael.factor=2");
  EXPECT_THAT(d[1].message, HasSubstr("parameter 'factor' expects double, got 'abc'"));
  EXPECT_EQ(d[1].where.file, "--set scale.factor=abc");
  EXPECT_THAT(d[2].message, HasSubstr("unknown parameter 'gain'"));
  EXPECT_THROW(Override::parse("scale=2"), std::invalid_argument);
  EXPECT_THROW(Override::parse("scale.factor"), std::invalid_argument);
}

// `enabled: false` leaves a node out (a sink a run should not write, in the
// file or with --set ID.enabled=false); what reads a disabled node is an
// error naming both, and gates and mode-subgraph nodes cannot be disabled.
TEST(Validation, ADisabledNodeIsLeftOut) {
  const std::string graph = R"(nodes:
  - {id: source, type: scalar_source, params: {count: 3}}
  - {id: scale, type: scale, inputs: {in: source/value}}
  - {id: console, type: console_sink, enabled: false}
)";
  const auto ids = [&](const LoadOptions& load) { return Graph::from_string(graph, load, GRASPFLOW_TEST_DATA_DIR).node_ids(); };
  EXPECT_EQ(ids({}), (std::vector<std::string>{"source", "scale"}));
  LoadOptions on;
  on.overrides = {Override::parse("console.enabled=true")};
  EXPECT_EQ(ids(on).size(), 3u);
  LoadOptions off;
  off.overrides = {Override::parse("scale.enabled=false"), Override::parse("console.enabled=true")};
  EXPECT_EQ(ids(off), (std::vector<std::string>{"source", "console"}));
  // Something reads it: one error, at the reader, naming where it was disabled.
  LoadOptions read;
  read.overrides = {Override::parse("source.enabled=false")};
  auto d = diagnostics_of(graph, read);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].node, "scale");
  EXPECT_THAT(d[0].message, HasSubstr("input 'in' reads 'source/value', but node 'source' is disabled "
                                      "(enabled: false, at --set source.enabled=false)"));
  LoadOptions bad;
  bad.overrides = {Override::parse("console.enabled=maybe")};
  d = diagnostics_of(graph, bad);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_THAT(d[0].message, HasSubstr("'enabled' must be true or false"));
  d = diagnostics_of(R"(nodes:
  - {id: source, type: scalar_source}
  - id: gate
    type: mode_gate
    enabled: false
    inputs: {value: source/value}
    modes:
      high: {rule: scalar_band, params: {min: 0.5}, subgraph: modules/double.yaml, inputs: {value: source/value}}
  - {id: inner, module: modules/double.yaml, inputs: {value: source/value}, enabled: false}
)");
  ASSERT_EQ(d.size(), 2u);
  EXPECT_THAT(d[0].message, HasSubstr("'enabled' applies to node entries, not to a subgraph instance"));
  EXPECT_EQ(d[0].where.line, 9);
  EXPECT_THAT(d[1].message, HasSubstr("a mode_gate cannot be disabled"));
  EXPECT_EQ(d[1].where.line, 5);
}

// A variant graph: `base:` names a graph; its `nodes:` replace the base's
// node of the same id where it stands, or are added; its `set:` sets
// parameters like --set; the command line applies after it.
std::filesystem::path write_file(const std::filesystem::path& p, const std::string& text) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p) << text;
  return p;
}

TEST(Variant, ReplacesNodesSetsParametersAndTheCommandLineWins) {
  const auto dir = temp_path("graspflow_variant");
  std::filesystem::remove_all(dir);
  write_file(dir / "base.yaml", R"(name: base
execution: {max_in_flight: 8}
nodes:
  - {id: source, type: scalar_source, params: {values: [1, 2, 3]}}
  - {id: scale, type: scale, inputs: {in: source/value}, params: {factor: 2}}
)");
  const auto variant = write_file(dir / "v" / "variant.yaml", R"(name: variant
base: ../base.yaml
execution: {threads: 1}
nodes:
  - {id: source, type: scalar_source, params: {values: [10, 20]}}
  - {id: again, type: scale, inputs: {in: scale/out}, params: {factor: 10}}
set:
  scale.factor: 3
)");
  auto run = [&](const LoadOptions& load) {
    Graph g = Graph::load(variant.string(), load);
    std::vector<double> out;
    RunOptions options;
    options.on_frame_values = [&](const FrameRecord&, const FrameValues& v) {
      if (const Scalar* s = v.get<Scalar>("again/out")) out.push_back(s->value);
    };
    g.run(options);
    return std::make_pair(g.node_ids(), out);
  };
  // Execution key by key: the variant's threads, the base's in-flight limit.
  const Graph loaded = Graph::load(variant.string());
  EXPECT_EQ(loaded.execution().threads, 1);
  EXPECT_EQ(loaded.execution().max_in_flight, 8);
  const auto [ids, out] = run({});
  EXPECT_THAT(ids, ::testing::ElementsAre("source", "scale", "again"));  // replaced in place
  EXPECT_THAT(out, ::testing::ElementsAre(300.0, 600.0));
  LoadOptions cli;
  cli.overrides = {Override::parse("scale.factor=5")};
  EXPECT_THAT(run(cli).second, ::testing::ElementsAre(500.0, 1000.0));
}

TEST(Variant, ErrorsNameTheirFileAndLine) {
  const auto dir = temp_path("graspflow_variant_errors");
  std::filesystem::remove_all(dir);
  write_file(dir / "base.yaml", R"(nodes:
  - {id: source, type: scalar_source}
  - {id: scale, type: scale, inputs: {in: source/value}, params: {facter: 2}}
)");
  const auto v = write_file(dir / "variant.yaml", R"(base: base.yaml
set:
  scael.factor: 3
  scale: 3
nodes:
  - {id: source, type: no_such_type}
)");
  const auto d = Graph::validate(v.string());
  std::string all;
  for (const auto& x : d) all += x.format() + "\n";
  ASSERT_EQ(d.size(), 5u) << all;
  EXPECT_THAT(d[0].format(), HasSubstr("variant.yaml:3:3: no node 'scael' in the graph (did you mean 'scale'?)"));
  EXPECT_THAT(d[1].format(), HasSubstr("variant.yaml:4:3: 'scale' in 'set': expected NODE.PARAM"));
  EXPECT_THAT(d[2].format(), HasSubstr("variant.yaml:6:24: node 'source': unknown node type 'no_such_type'"));
  // The base's own mistake names the base's line.
  EXPECT_THAT(d[3].format(), HasSubstr("base.yaml:3:75: node 'scale': unknown parameter 'facter'"));
  EXPECT_THAT(d[4].message, HasSubstr("no source node"));  // the replaced one has no known type
  // A missing base, a variant based on itself, a gate replaced.
  write_file(dir / "missing.yaml", "base: nowhere.yaml\n");
  const auto m = Graph::validate((dir / "missing.yaml").string());
  ASSERT_EQ(m.size(), 1u);
  EXPECT_THAT(m[0].format(), HasSubstr("nowhere.yaml"));
  EXPECT_THAT(m[0].format(), HasSubstr("the base graph of " + (dir / "missing.yaml").string() + ":1"));
  write_file(dir / "a.yaml", "base: b.yaml\n");
  write_file(dir / "b.yaml", "base: a.yaml\n");
  const auto loop = Graph::validate((dir / "a.yaml").string());
  ASSERT_EQ(loop.size(), 1u);
  EXPECT_THAT(loop[0].format(), HasSubstr("b.yaml:1:7: base graph"));
  EXPECT_THAT(loop[0].format(), HasSubstr("is this graph or one it is based on"));
  write_file(dir / "gate.yaml", "base: " GRASPFLOW_SOURCE_DIR "/graphs/paper.yaml\nnodes:\n  - {id: gate, type: scale}\n");
  const auto g = Graph::validate((dir / "gate.yaml").string());
  ASSERT_EQ(g.size(), 1u);
  EXPECT_THAT(g[0].format(), HasSubstr("gate.yaml:3:5: node 'gate': a variant cannot replace 'gate'"));
}

TEST(Validation, MissingGraphFile) {
  const auto d = Graph::validate("/nonexistent/graph.yaml");
  ASSERT_EQ(d.size(), 1u);
  EXPECT_THAT(d[0].format(), HasSubstr("/nonexistent/graph.yaml: graph file not found"));
}

TEST(Validation, ShippedGraphsAreValid) {
  for (const auto& entry : std::filesystem::directory_iterator(GRASPFLOW_SOURCE_DIR "/graphs")) {
    if (entry.path().extension() != ".yaml") continue;
    const auto d = Graph::validate(entry.path().string());
    EXPECT_TRUE(d.empty()) << entry.path() << ": " << (d.empty() ? "" : d[0].format());
  }
}

}  // namespace
}  // namespace graspflow::test
