// Simulator speed: one frame (ray cast + ToF noise + IMU + ground truth) per
// camera model, against the 16.7 ms budget of a 60 Hz camera.
//
//   build/bench/sim_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <string>

#include "sim/simulator.h"

namespace {

using namespace graspflow::sources;

const char* kCameras[] = {"camboard_nano", "pmd_224x172", "qvga_320x240", "vga_640x480"};
const char* kScenes[] = {"table_objects", "crowded_table", "door_knob", "pot_handle"};

void BM_SimFrame(benchmark::State& state) {
  const std::string root = GRASPFLOW_SOURCE_DIR "/configs/";
  const Scene scene = load_scene(root + "scenes/" + kScenes[state.range(1)] + ".yaml");
  const CameraModel camera = load_camera(root + "cameras/" + kCameras[state.range(0)] + ".yaml");
  const Simulator sim(scene, camera, 1);
  int frame = 0;
  for (auto _ : state) {
    SimFrame f = sim.frame(frame);
    benchmark::DoNotOptimize(f.depth.depth.data());
    frame = (frame + 1) % sim.frames();
  }
  state.SetLabel(std::string(kCameras[state.range(0)]) + " " + kScenes[state.range(1)]);
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()),
                                                      benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimFrame)->ArgsProduct({{0, 1, 2, 3}, {0, 1, 2, 3}})->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
