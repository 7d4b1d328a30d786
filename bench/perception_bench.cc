// The paper pipeline's per-frame work, node by node and end to end, on
// simulated frames rendered once up front (so only perception is timed).
//
//   build/bench/perception_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <string>

#include "perception/geometry.h"
#include "perception/paper_modes.h"
#include "sources/simulator.h"

namespace {

using namespace graspflow;
using namespace graspflow::perception;

const char* kCameras[] = {"camboard_nano", "pmd_224x172", "vga_640x480"};

DepthFrame frame_for(int camera) {
  const std::string root = GRASPFLOW_SOURCE_DIR "/configs/";
  const sources::Scene scene = sources::load_scene(root + "scenes/table_objects.yaml");
  const sources::Simulator sim(scene, sources::load_camera(root + "cameras/" + kCameras[camera] + ".yaml"), 1);
  return sim.frame(90).depth;
}

void BM_RangeToCloud(benchmark::State& state) {
  const DepthFrame f = frame_for(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(cloud_from_depth(f, {0.05, 1.0, 1}).valid.size());
  state.SetLabel(kCameras[state.range(0)]);
}
BENCHMARK(BM_RangeToCloud)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

void BM_RansacPlane(benchmark::State& state) {
  const PointCloud c = cloud_from_depth(frame_for(static_cast<int>(state.range(0))), {0.05, 1.0, 1});
  RansacOptions o;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    o.seed = seed++;
    benchmark::DoNotOptimize(ransac_plane(c, o).inliers);
  }
  state.SetLabel(kCameras[state.range(0)]);
}
BENCHMARK(BM_RansacPlane)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

void BM_PlaneObjects(benchmark::State& state) {
  const PointCloud c = cloud_from_depth(frame_for(static_cast<int>(state.range(0))), {0.05, 1.0, 1});
  const PlaneEstimate p = ransac_plane(c, {});
  for (auto _ : state) benchmark::DoNotOptimize(objects_on_plane(c, p, {}).objects.size());
  state.SetLabel(kCameras[state.range(0)]);
}
BENCHMARK(BM_PlaneObjects)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

// cloud -> plane -> orientation -> tabletop analysis, as the paper graph does per frame.
void BM_TabletopFrame(benchmark::State& state) {
  const DepthFrame f = frame_for(static_cast<int>(state.range(0)));
  Gravity g;
  g.known = true;
  g.down = {0, 1, 0};
  RansacOptions o;
  std::uint64_t seed = 1;
  for (auto _ : state) {
    const PointCloud c = cloud_from_depth(f, {0.05, 1.0, 1});
    o.seed = seed++;
    PlaneEstimate p = ransac_plane(c, o);
    classify_orientation(p, g, 15);
    benchmark::DoNotOptimize(objects_on_plane(c, p, {}).objects.size());
  }
  state.SetLabel(kCameras[state.range(0)]);
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_TabletopFrame)->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
