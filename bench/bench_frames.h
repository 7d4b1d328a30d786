// Frames the perception benchmarks share: rendered once, before timing.
#pragma once

#include <cmath>
#include <string>

#include "sim/simulator.h"

namespace graspflow::bench {

inline const char* const kCameras[] = {"camboard_nano", "pmd_224x172", "qvga_320x240", "vga_640x480"};
constexpr int kCameraCount = 4;

inline sources::CameraModel camera(int index) {
  return sources::load_camera(std::string(GRASPFLOW_SOURCE_DIR "/configs/cameras/") + kCameras[index] + ".yaml");
}

/// Frame 90 of table_objects (box, mug, ball) through camera `index`.
inline DepthFrame table_frame(int index) {
  const sources::Scene scene = sources::load_scene(GRASPFLOW_SOURCE_DIR "/configs/scenes/table_objects.yaml");
  return sources::Simulator(scene, camera(index), 1).frame(90).depth;
}

/// A table with `n` boxes (6 x 4 x 8 cm) on a grid, seen from 45 cm above and
/// in front: the cost of the analysis against the number of objects.
inline DepthFrame table_with_boxes(int n, int camera_index) {
  using sources::Primitive;
  using sources::Shape;
  sources::Scene s;
  s.primitives.push_back({Shape::kPlane, Eigen::Matrix3d::Identity(), Eigen::Vector3d::Zero(),
                          Eigen::Vector3d::Zero(), -1, false, "table"});
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  for (int i = 0; i < n; ++i) {
    const double x = (i % side - (side - 1) / 2.0) * 0.1, y = (i / side - (side - 1) / 2.0) * 0.1;
    s.primitives.push_back({Shape::kBox, Eigen::Matrix3d::Identity(), {x, y, 0.04}, {0.03, 0.02, 0.04},
                            -1, false, "box" + std::to_string(i)});
  }
  s.trajectory.from = s.trajectory.to = {0.0, -0.3, 0.45};
  s.trajectory.tremor_mm = 0;
  return sources::Simulator(s, camera(camera_index), 1).frame(0).depth;
}

}  // namespace graspflow::bench
