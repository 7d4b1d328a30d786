// The paper pipeline's per-frame work, node by node and end to end, on
// simulated frames rendered once up front (so only perception is timed).
//
//   build/bench/perception_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <string>
#include <utility>

#include "perception/perception.h"
#include "perception/tracking.h"
#include "builtin/paper_modes.h"
#include "bench_frames.h"

namespace {

using namespace graspflow;
using namespace graspflow::perception;

using graspflow::bench::kCameras;
DepthFrame frame_for(int camera) { return graspflow::bench::table_frame(camera); }

void BM_RangeToCloud(benchmark::State& state) {
  const DepthFrame f = frame_for(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(cloud_from_depth(f, {0.05, 1.0, 1}).valid.size());
  state.SetLabel(kCameras[state.range(0)]);
}
BENCHMARK(BM_RangeToCloud)->DenseRange(0, graspflow::bench::kCameraCount - 1)->Unit(benchmark::kMicrosecond);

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
BENCHMARK(BM_RansacPlane)->DenseRange(0, graspflow::bench::kCameraCount - 1)->Unit(benchmark::kMicrosecond);

void BM_PlaneObjects(benchmark::State& state) {
  const PointCloud c = cloud_from_depth(frame_for(static_cast<int>(state.range(0))), {0.05, 1.0, 1});
  const PlaneEstimate p = ransac_plane(c, {});
  for (auto _ : state) benchmark::DoNotOptimize(objects_on_plane(c, p, {}).objects.size());
  state.SetLabel(kCameras[state.range(0)]);
}
BENCHMARK(BM_PlaneObjects)->DenseRange(0, graspflow::bench::kCameraCount - 1)->Unit(benchmark::kMicrosecond);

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
BENCHMARK(BM_TabletopFrame)->DenseRange(0, graspflow::bench::kCameraCount - 1)->Unit(benchmark::kMicrosecond);

// The tabletop analyser's segmentation (objects_on_plane with
// graphs/modes/tabletop.yaml's wall, beyond_share and low_join rules) on one
// frame's cloud and plane. Arg 0: the camera; arg 1: see below: the cost of
// following each cluster out of the prism, and of joining low pieces.
void tabletop_segment(benchmark::State& state, const DepthFrame& f) {
  Gravity g;
  g.known = true;
  g.down = {0, 1, 0};
  const PointCloud c = cloud_from_depth(f, {0.05, 1.0, 1});
  RansacOptions ro;
  ro.seed = 1;
  PlaneEstimate p = ransac_plane(c, ro);
  classify_orientation(p, g, 15);
  PlaneObjectsOptions o;
  o.min_height = 0, o.max_height = 0.35, o.max_gap = 0.02, o.min_points = 25, o.wall_flatness = 0.25;
  o.max_distance = 1.0;
  o.beyond_share = state.range(1) >= 1 ? 1.0 : 0.0;
  o.low_join = state.range(1) >= 2;
  for (auto _ : state) benchmark::DoNotOptimize(objects_on_plane(c, p, o).objects.size());
  state.SetLabel(std::string(kCameras[state.range(0)]) + (c.camera.noise.known() ? "" : " (no noise model)"));
}
void BM_TabletopSegment(benchmark::State& state) { tabletop_segment(state, frame_for(static_cast<int>(state.range(0)))); }
// The crowded table (frame 60: a plate just out of the CamBoard's band, which
// low_join joins, a tray, a book, a board).
void BM_TabletopSegmentCrowded(benchmark::State& state) {
  const sources::Scene scene = sources::load_scene(GRASPFLOW_SOURCE_DIR "/configs/scenes/crowded_table.yaml");
  tabletop_segment(state, sources::Simulator(scene, graspflow::bench::camera(static_cast<int>(state.range(0))), 1)
                              .frame(60)
                              .depth);
}
// Arg 1: 0 = the rules off, 1 = beyond_share, 2 = beyond_share and low_join
// (graphs/modes/tabletop.yaml).
BENCHMARK(BM_TabletopSegmentCrowded)
    ->ArgsProduct({benchmark::CreateDenseRange(0, graspflow::bench::kCameraCount - 1, 1), {1, 2}})
    ->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_TabletopSegment)
    ->ArgsProduct({benchmark::CreateDenseRange(0, graspflow::bench::kCameraCount - 1, 1), {0, 1, 2}})
    ->Unit(benchmark::kMicrosecond);

// The tabletop rule's support seen edge-on (find_base_support), on the
// frames where it runs: a prominent vertical plane. Arg 0: the shelf (a board
// with a jar and a can: found), 1: the door lever (nothing stands on it);
// arg 1: the camera. Compare with BM_TabletopFrame of the same camera.
void BM_BaseSupport(benchmark::State& state) {
  const char* scene = state.range(0) == 0 ? "shelf" : "door_lever";
  const int cam = static_cast<int>(state.range(1));
  const sources::SimFrame f = sources::Simulator(
      sources::load_scene(std::string(GRASPFLOW_SOURCE_DIR "/configs/scenes/") + scene + ".yaml"),
      graspflow::bench::camera(cam), 1).frame(60);
  const PointCloud c = cloud_from_depth(f.depth, {0.05, 1.0, 1});
  Gravity g;
  g.known = true;
  const Eigen::Vector3d up = f.pose.rotation.transpose() * Eigen::Vector3d::UnitZ();
  g.down = {-up.x(), -up.y(), -up.z()};
  PlaneEstimate wall = ransac_plane(c, {});
  classify_orientation(wall, g, 15);
  std::size_t found = 0;
  for (auto _ : state) {
    const auto s = find_base_support(c, wall, up, {});
    found += s.has_value();
    benchmark::DoNotOptimize(s);
  }
  state.SetLabel(std::string(scene) + " " + kCameras[cam] + (found > 0 ? " (found)" : " (none)"));
}
BENCHMARK(BM_BaseSupport)->ArgsProduct({{0, 1}, {0, 3}})->Unit(benchmark::kMicrosecond);

// Frame 60 of the cabinet pull scene by camera `cam`, and its door plane.
std::pair<PointCloud, PlaneEstimate> cabinet_door(int cam) {
  const sources::SimFrame f = sources::Simulator(
      sources::load_scene(std::string(GRASPFLOW_SOURCE_DIR "/configs/scenes/cabinet_pull.yaml")),
      graspflow::bench::camera(cam), 1).frame(60);
  PointCloud c = cloud_from_depth(f.depth, {0.05, 1.0, 1});
  PlaneEstimate door = ransac_plane(c, {});
  return {std::move(c), std::move(door)};
}

// The doorknob branch's analysis of a cabinet door with a pull 7 mm proud,
// without (arg 0: 0) and with (1) the relief search in the plane's band
// (ReliefOptions); arg 1: the camera. The plane is found once, as the gate's
// RANSAC node does before the branch runs.
void BM_DoorObjects(benchmark::State& state) {
  const int cam = static_cast<int>(state.range(1));
  const auto [c, door] = cabinet_door(cam);
  PlaneObjectsOptions o;  // graphs/modes/doorknob.yaml's segment
  o.min_height = 0, o.max_height = 0.15, o.max_gap = 0.02, o.min_points = 8, o.outer = true;
  o.surface_share = 0.8, o.max_extent = 1.0, o.max_distance = 1.0;
  o.relief.enabled = state.range(0) == 1;
  std::size_t found = 0;
  for (auto _ : state) {
    const Objects objects = objects_on_plane(c, door, o);
    found += objects.objects.size();
    benchmark::DoNotOptimize(objects);
  }
  state.SetLabel(std::string(kCameras[cam]) + (o.relief.enabled ? " relief" : "") + " (" +
                 std::to_string(found / std::max<std::size_t>(1, state.iterations())) + " objects)");
}
BENCHMARK(BM_DoorObjects)->ArgsProduct({{0, 1}, {0, 3}})->Unit(benchmark::kMicrosecond);

// The relief search alone (relief_mask), on BM_DoorObjects' frames.
void BM_ReliefMask(benchmark::State& state) {
  const int cam = static_cast<int>(state.range(0));
  const auto [c, door] = cabinet_door(cam);
  ReliefOptions o;
  o.enabled = true;
  std::size_t n = 0;
  for (auto _ : state) {
    const auto m = relief_mask(c, door, o);
    n = static_cast<std::size_t>(std::count(m.begin(), m.end(), 1));
    benchmark::DoNotOptimize(m);
  }
  state.SetLabel(std::string(kCameras[cam]) + " (" + std::to_string(n) + " of " +
                 std::to_string(door.inliers) + " inliers relief)");
}
BENCHMARK(BM_ReliefMask)->Arg(0)->Arg(3)->Unit(benchmark::kMicrosecond);

// Cost against the number of objects: a tabletop frame with 1-16 boxes.
void BM_TabletopObjects(benchmark::State& state) {
  const DepthFrame f = graspflow::bench::table_with_boxes(static_cast<int>(state.range(0)),
                                                          static_cast<int>(state.range(1)));
  RansacOptions o;
  std::uint64_t seed = 1;
  std::size_t found = 0;
  for (auto _ : state) {
    const PointCloud c = cloud_from_depth(f, {0.05, 1.0, 1});
    o.seed = seed++;
    const PlaneEstimate p = ransac_plane(c, o);
    found = objects_on_plane(c, p, {}).objects.size();
    benchmark::DoNotOptimize(found);
  }
  state.counters["objects"] = static_cast<double>(found);
  state.SetLabel(kCameras[state.range(1)]);
}
BENCHMARK(BM_TabletopObjects)->ArgsProduct({{1, 4, 9, 16}, {0, 3}})->Unit(benchmark::kMicrosecond);

// Tracking and intent per frame (track_objects: the support's robust refit,
// association, the filters, the closing speeds), for a tabletop frame's 1-16
// boxes at 160x120, with smoothing, the plane's motion and the gyro on (its
// most work, as in graphs/paper.yaml): compare with BM_TabletopFrame/0, the
// frame it follows.
void BM_TrackObjects(benchmark::State& state) {
  const DepthFrame f = graspflow::bench::table_with_boxes(static_cast<int>(state.range(0)), 0);
  const PointCloud c = cloud_from_depth(f, {0.05, 1.0, 1});
  const PlaneEstimate p = ransac_plane(c, {});
  const Objects detected = objects_on_plane(c, p, {});
  TrackerOptions o;
  o.plane_motion = true;
  ObjectTracker tracker(o);
  const Vec3 gyro{0.01, -0.02, 0.005};
  int frame = 0;
  for (auto _ : state) {
    // The camera comes 2 mm nearer each frame: every object moves towards it.
    Objects in = detected;
    const double shift = 0.002 * (frame % 100);
    for (auto& obj : in.objects) {
      obj.centroid[2] -= shift;
      for (auto& g : obj.grasp) g[2] -= shift;
    }
    auto now = support_plane(&c, p, o.plane_max_curvature);  // the refit's work (the cloud stays)
    if (now) now->d -= shift;
    benchmark::DoNotOptimize(tracker.update(in, frame / 60.0, gyro, c.camera.noise, now).target);
    ++frame;
  }
  state.counters["objects"] = static_cast<double>(detected.objects.size());
}
BENCHMARK(BM_TrackObjects)->Arg(1)->Arg(4)->Arg(9)->Arg(16)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
