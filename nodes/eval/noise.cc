#include "noise.h"

#include <cmath>

#include "perception/perception.h"
#include "sim/simulator.h"

namespace graspflow::eval {

std::vector<PlanarNoise> planar_noise(const sources::CameraModel& camera, const std::vector<double>& distances,
                                      int frames, std::uint64_t seed) {
  std::vector<PlanarNoise> out;
  for (double d : distances) {
    sources::Scene s;
    s.primitives.push_back({sources::Shape::kPlane, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(),
                            Eigen::Vector3d::Zero(), -1, false, "wall"});
    s.trajectory.from = s.trajectory.to = {0, 0, d};
    s.trajectory.look_at = {0, 0, 0};
    s.trajectory.tremor_mm = 0;
    s.frames = std::max(1, frames);
    const sources::Simulator sim(s, camera, seed);
    PlanarNoise n;
    n.distance = d;
    n.model_std_mm = 1000.0 * camera.noise.std_at(d);
    n.histogram.assign(static_cast<std::size_t>(2 * -n.lo_mm / n.bin_mm), 0);
    double sum = 0, sq = 0;
    for (int f = 0; f < frames; ++f) {
      const PointCloud c = perception::cloud_from_depth(sim.frame(f).depth, {0.0, 1e9, 1});
      perception::RansacOptions o;
      o.threshold = 0.05;  // every point of the wall is an inlier: the fit is least squares
      o.seed = seed + static_cast<std::uint64_t>(f);
      const PlaneEstimate p = perception::ransac_plane(c, o);
      if (!p.found) continue;
      for (int i : c.valid) {
        const auto& q = c.points[static_cast<std::size_t>(i)];
        const double r = 1000.0 * (p.normal[0] * q[0] + p.normal[1] * q[1] + p.normal[2] * q[2] + p.d);
        sum += r;
        sq += r * r;
        ++n.points;
        const double k = std::floor((r - n.lo_mm) / n.bin_mm);
        if (k >= 0 && k < static_cast<double>(n.histogram.size())) ++n.histogram[static_cast<std::size_t>(k)];
      }
    }
    if (n.points > 0) {
      n.mean_mm = sum / static_cast<double>(n.points);
      n.std_mm = std::sqrt(std::max(0.0, sq / static_cast<double>(n.points) - n.mean_mm * n.mean_mm));
    }
    out.push_back(std::move(n));
  }
  return out;
}

}  // namespace graspflow::eval
