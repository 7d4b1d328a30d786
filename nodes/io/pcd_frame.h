// PCD files as depth frames. An organized cloud from a pinhole camera maps
// to a range image exactly: depth = z per pixel, and the intrinsics are fitted
// from the points (u = fx x/z + cx, v = fy y/z + cy). An unorganized cloud is
// projected with given intrinsics. NaN/Inf points become invalid pixels.
#pragma once

#include <string>
#include <vector>

#include "messages/messages.h"

namespace graspflow::sources {

struct PcdLoadOptions {
  CameraIntrinsics unorganized_camera;  ///< used only for unorganized clouds
};

/// Loads one PCD file; throws std::runtime_error naming the file.
DepthFrame load_pcd_frame(const std::string& path, const PcdLoadOptions& options);

/// A .pcd file, or the sorted .pcd files of a folder; throws when there are none.
std::vector<std::string> list_pcd_files(const std::string& path);

/// Fits u = f * x/z + c (least squares) over valid organized points along one
/// image axis; returns false when the points do not determine it.
bool fit_axis(const std::vector<double>& ratio, const std::vector<double>& pixel, double& f,
              double& c);

}  // namespace graspflow::sources
