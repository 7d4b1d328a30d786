// Range image -> organized point cloud.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "graspflow/params.h"
#include "messages/messages.h"

namespace graspflow::perception {

struct CloudOptions {
  double min_range = 0.0;  ///< metres; points nearer are dropped
  /// Metres; points farther are dropped. 0: the camera's own max_range (the
  /// frame's CameraIntrinsics: its camera file or camera.yaml), so that a
  /// graph serves a 1 m ToF camera and a 4 m Kinect alike.
  double max_range = 0.0;
  int stride = 1;          ///< keep every stride-th pixel in u and v
  /// Mixed pixels: a point whose neighbours on both sides (left and right, or
  /// above and below) lie within this angle of its viewing ray sits in a
  /// depth jump, between a silhouette and what is behind it (flying pixels,
  /// stereo streaks, smoothed edges): dropped (degrees; 0 = keep).
  double veil_deg = 0.0;
  double veil_min_jump = 0.02;  ///< ... each neighbour this share of the depth away along the ray
  void visit(ParamVisitor& v);
};

/// Back-projects valid, unflagged pixels (z > 0, finite, flags == 0) to 3D.
PointCloud cloud_from_depth(const DepthFrame& frame, const CloudOptions& options);

}  // namespace graspflow::perception
