// The same tabletop frames through graspflow's pipeline and through the plain
// PCL tutorial pipeline (SACSegmentation -> ProjectInliers -> ConvexHull ->
// ExtractPolygonalPrismData -> EuclideanClusterExtraction -> PCA), in the same
// process, one core. Compare BM_Graspflow/N with BM_PclTutorial/N (N: camera).
//
//   build/bench/pcl_pipeline_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <pcl/ModelCoefficients.h>
#include <pcl/common/pca.h>
#include <pcl/filters/project_inliers.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/extract_polygonal_prism_data.h>
#include <pcl/segmentation/sac_segmentation.h>
#include <pcl/surface/convex_hull.h>

#include <cstdio>
#include <map>
#include <string>

#include "perception/perception.h"
#include "bench_frames.h"

namespace {

using namespace graspflow;
using namespace graspflow::perception;

using graspflow::bench::kCameras;
DepthFrame frame_for(int camera) { return graspflow::bench::table_frame(camera); }

void rate(benchmark::State& state) {
  state.SetLabel(kCameras[state.range(0)]);
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// graspflow: organized cloud, RANSAC on a subsample, hull prism, grid components, boxes.
void BM_Graspflow(benchmark::State& state) {
  const DepthFrame f = frame_for(static_cast<int>(state.range(0)));
  std::size_t objects = 0;
  for (auto _ : state) {
    const PointCloud c = cloud_from_depth(f, {0.05, 1.0, 1});
    const PlaneEstimate p = ransac_plane(c, {});
    objects = objects_on_plane(c, p, {}).objects.size();
    benchmark::DoNotOptimize(objects);
  }
  state.counters["objects"] = static_cast<double>(objects);
  rate(state);
}
BENCHMARK(BM_Graspflow)->DenseRange(0, graspflow::bench::kCameraCount - 1)->Unit(benchmark::kMillisecond);

// The PCL tutorial way, with the same thresholds (12 mm plane, 150 iterations,
// objects 1.2-35 cm above the plane, 2 cm cluster tolerance, >= 25 points).
void BM_PclTutorial(benchmark::State& state) {
  const DepthFrame f = frame_for(static_cast<int>(state.range(0)));
  const PointCloud organized = cloud_from_depth(f, {0.05, 1.0, 1});
  pcl::PointCloud<pcl::PointXYZ>::Ptr cloud(new pcl::PointCloud<pcl::PointXYZ>);
  for (int i : organized.valid) {
    const auto& p = organized.points[i];
    cloud->push_back(pcl::PointXYZ(p[0], p[1], p[2]));
  }
  std::size_t objects = 0;
  for (auto _ : state) {
    pcl::SACSegmentation<pcl::PointXYZ> seg;
    seg.setOptimizeCoefficients(true);
    seg.setModelType(pcl::SACMODEL_PLANE);
    seg.setMethodType(pcl::SAC_RANSAC);
    seg.setDistanceThreshold(0.012);
    seg.setMaxIterations(150);
    seg.setInputCloud(cloud);
    pcl::PointIndices::Ptr inliers(new pcl::PointIndices);
    pcl::ModelCoefficients::Ptr coefficients(new pcl::ModelCoefficients);
    seg.segment(*inliers, *coefficients);
    if (inliers->indices.empty()) continue;

    pcl::ProjectInliers<pcl::PointXYZ> proj;
    proj.setModelType(pcl::SACMODEL_PLANE);
    proj.setInputCloud(cloud);
    proj.setIndices(inliers);
    proj.setModelCoefficients(coefficients);
    pcl::PointCloud<pcl::PointXYZ>::Ptr projected(new pcl::PointCloud<pcl::PointXYZ>);
    proj.filter(*projected);

    pcl::ConvexHull<pcl::PointXYZ> hull;
    hull.setInputCloud(projected);
    hull.setDimension(2);
    pcl::PointCloud<pcl::PointXYZ>::Ptr hull_points(new pcl::PointCloud<pcl::PointXYZ>);
    hull.reconstruct(*hull_points);

    pcl::ExtractPolygonalPrismData<pcl::PointXYZ> prism;
    prism.setInputCloud(cloud);
    prism.setInputPlanarHull(hull_points);
    prism.setHeightLimits(0.012, 0.35);
    pcl::PointIndices::Ptr above(new pcl::PointIndices);
    prism.segment(*above);

    pcl::search::KdTree<pcl::PointXYZ>::Ptr tree(new pcl::search::KdTree<pcl::PointXYZ>);
    tree->setInputCloud(cloud, pcl::IndicesConstPtr(new pcl::Indices(above->indices)));
    pcl::EuclideanClusterExtraction<pcl::PointXYZ> ec;
    ec.setClusterTolerance(0.02);
    ec.setMinClusterSize(25);
    ec.setSearchMethod(tree);
    ec.setInputCloud(cloud);
    ec.setIndices(above);
    std::vector<pcl::PointIndices> clusters;
    ec.extract(clusters);

    for (const auto& cl : clusters) {
      pcl::PCA<pcl::PointXYZ> pca;
      pca.setInputCloud(cloud);
      pca.setIndices(pcl::IndicesPtr(new pcl::Indices(cl.indices)));
      benchmark::DoNotOptimize(pca.getEigenVectors());
    }
    objects = clusters.size();
  }
  state.counters["objects"] = static_cast<double>(objects);
  rate(state);
}
BENCHMARK(BM_PclTutorial)->DenseRange(0, graspflow::bench::kCameraCount - 1)->Unit(benchmark::kMillisecond);

// Prints as usual and keeps each benchmark's median (or single) real time, so
// that main can print the PCL / graspflow ratio per camera.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  RatioReporter() : ConsoleReporter(OO_None) {}
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& r : runs) {
      const bool median = r.run_type == Run::RT_Aggregate && r.aggregate_name == "median";
      const bool single = r.run_type == Run::RT_Iteration && r.repetitions <= 1;
      if (median || single) times[r.run_name.function_name][r.run_name.args] = r.GetAdjustedRealTime();
    }
  }
  std::map<std::string, std::map<std::string, double>> times;  // function -> camera index -> ms
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const auto& ours = reporter.times["BM_Graspflow"];
  const auto& pcl = reporter.times["BM_PclTutorial"];
  std::printf("\n%-14s %12s %12s %8s\n", "camera", "graspflow ms", "PCL ms", "PCL/ours");
  for (const auto& [camera, ms] : ours) {
    const auto it = pcl.find(camera);
    if (it == pcl.end()) continue;
    std::printf("%-14s %12.3f %12.3f %7.1fx\n", kCameras[std::stoi(camera)], ms, it->second, it->second / ms);
  }
  benchmark::Shutdown();
  return 0;
}
