// Framework overhead: the same per-frame work as plain function calls and as
// a graspflow graph (source + a chain of K `scale` nodes), in one process.
//
//   build/bench/framework_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <string>

#include "builtin/builtin.h"
#include "builtin/scalar_nodes.h"
#include "graspflow/graph.h"

namespace {

constexpr int kFrames = 2000;

std::string chain_graph(int k, int threads, int in_flight) {
  std::string yaml = "execution: {max_in_flight: " + std::to_string(in_flight) +
                     ", threads: " + std::to_string(threads) +
                     "}\nnodes:\n  - {id: source, type: scalar_source, params: {count: " +
                     std::to_string(kFrames) + ", amplitude: 1, period: 50}}\n";
  std::string prev = "source/value";
  for (int i = 0; i < k; ++i) {
    const std::string id = "s" + std::to_string(i);
    yaml += "  - {id: " + id + ", type: scale, inputs: {in: " + prev + "}, params: {factor: 1.0001}}\n";
    prev = id + "/out";
  }
  return yaml;
}

// Baseline: the same arithmetic without the framework (signal + K scalings).
void BM_PlainCalls(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  const graspflow::demo::SignalSpec spec{0, 0, 1, 50};
  for (auto _ : state) {
    double acc = 0;
    for (int f = 0; f < kFrames; ++f) {
      double v = graspflow::demo::signal_at(spec, static_cast<std::uint64_t>(f));
      for (int i = 0; i < k; ++i) v = v * 1.0001 + 0.0;
      acc += v;
    }
    benchmark::DoNotOptimize(acc);
  }
  state.SetItemsProcessed(state.iterations() * kFrames);
}
BENCHMARK(BM_PlainCalls)->Arg(1)->Arg(4)->Arg(16);

// The graph: per frame a FrameState, K node bodies, ordering and outcome bookkeeping.
void BM_GraphChain(benchmark::State& state) {
  graspflow::nodes::builtin_library();
  const int k = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const std::string yaml = chain_graph(k, threads, 8);
  for (auto _ : state) {
    state.PauseTiming();
    graspflow::Graph g = graspflow::Graph::from_string(yaml);
    state.ResumeTiming();
    const auto report = g.run();
    benchmark::DoNotOptimize(report.frames);
  }
  state.SetItemsProcessed(state.iterations() * kFrames);
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * kFrames),
                         benchmark::Counter::kIsRate);
  // Wall time per (node, frame): the framework's cost of one node body call.
  state.counters["s_per_node_frame"] = benchmark::Counter(
      static_cast<double>(state.iterations() * kFrames * (k + 1)),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}
BENCHMARK(BM_GraphChain)
    ->ArgsProduct({{1, 4, 16}, {1, 2}})
    ->ArgNames({"nodes", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
