// PCD files as depth frames. An organized cloud from a pinhole camera maps
// to a range image exactly: depth = z per pixel, and the intrinsics are fitted
// from the points (u = fx x/z + cx, v = fy y/z + cy). An unorganized cloud is
// projected with given intrinsics. NaN/Inf points become invalid pixels.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "messages/messages.h"

namespace graspflow::sources {

struct PcdLoadOptions {
  CameraIntrinsics unorganized_camera;  ///< used only for unorganized clouds
};

/// What a PCD file's header says, checked against the file before any of it
/// is handed to PCL (whose 1.13 reader crashes on empty, random or
/// inconsistent files): a header ending in DATA, fields x, y and z (one
/// float each), SIZE/TYPE/COUNT for every field, at least one point, POINTS =
/// WIDTH x HEIGHT, data no larger than kMaxPcdBytes, and for binary data the
/// bytes the header promises. Throws std::runtime_error naming the file and
/// the problem.
struct PcdHeader {
  std::size_t width = 0, height = 0, points = 0;
  std::size_t point_bytes = 0;   ///< sum of SIZE x COUNT
  std::string data;              ///< ascii, binary or binary_compressed
  std::size_t header_bytes = 0;  ///< up to and including the DATA line
};
constexpr std::size_t kMaxPcdBytes = std::size_t{1} << 30;  ///< 1 GiB of point data
PcdHeader check_pcd_file(const std::string& path);

/// Loads one PCD file (after check_pcd_file); throws std::runtime_error naming the file.
DepthFrame load_pcd_frame(const std::string& path, const PcdLoadOptions& options);

/// A .pcd file, or the sorted .pcd files of a folder; throws when there are none.
std::vector<std::string> list_pcd_files(const std::string& path);

/// Fits u = f * x/z + c (least squares) over valid organized points along one
/// image axis; returns false when the points do not determine it.
bool fit_axis(const std::vector<double>& ratio, const std::vector<double>& pixel, double& f,
              double& c);

}  // namespace graspflow::sources
