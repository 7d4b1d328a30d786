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
  double max_range = 1.2;
  int stride = 1;          ///< keep every stride-th pixel in u and v
  void visit(ParamVisitor& v);
};

/// Back-projects valid, unflagged pixels (z > 0, finite, flags == 0) to 3D.
PointCloud cloud_from_depth(const DepthFrame& frame, const CloudOptions& options);

}  // namespace graspflow::perception
