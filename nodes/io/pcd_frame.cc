#include "io/pcd_frame.h"

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

namespace graspflow::sources {

namespace fs = std::filesystem;

bool fit_axis(const std::vector<double>& ratio, const std::vector<double>& pixel, double& f,
              double& c) {
  const std::size_t n = ratio.size();
  if (n < 2) return false;
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sx += ratio[i];
    sy += pixel[i];
    sxx += ratio[i] * ratio[i];
    sxy += ratio[i] * pixel[i];
  }
  const double dn = static_cast<double>(n);
  const double denom = dn * sxx - sx * sx;
  if (std::abs(denom) < 1e-12) return false;
  f = (dn * sxy - sx * sy) / denom;
  c = (sy - f * sx) / dn;
  return std::isfinite(f) && std::isfinite(c) && f > 0;
}

std::vector<std::string> list_pcd_files(const std::string& path) {
  std::error_code ec;
  if (fs::is_regular_file(path, ec)) return {path};
  if (!fs::is_directory(path, ec)) throw std::runtime_error(path + ": no such file or folder");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(path))
    if (e.is_regular_file() && e.path().extension() == ".pcd") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw std::runtime_error(path + ": folder has no .pcd files");
  return files;
}

DepthFrame load_pcd_frame(const std::string& path, const PcdLoadOptions& options) {
  if (!fs::exists(path)) throw std::runtime_error(path + ": missing");
  pcl::PointCloud<pcl::PointXYZ> cloud;
  pcl::PCDReader reader;
  // PCL prints its own error to stderr; the return code is what we trust.
  if (reader.read(path, cloud) < 0)
    throw std::runtime_error(path + ": not a readable PCD file (corrupt, truncated or no x/y/z)");
  DepthFrame frame;
  frame.origin = path;
  if (cloud.isOrganized() && cloud.height > 1) {
    const int w = static_cast<int>(cloud.width), h = static_cast<int>(cloud.height);
    frame.camera.width = w;
    frame.camera.height = h;
    frame.depth.assign(static_cast<std::size_t>(w) * h, 0.0f);
    frame.flags.assign(frame.depth.size(), kPixelNoReturn);
    std::vector<double> rx, pu, ry, pv;
    for (int v = 0; v < h; ++v) {
      for (int u = 0; u < w; ++u) {
        const auto& p = cloud.at(u, v);
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || p.z <= 0) continue;
        const std::size_t i = static_cast<std::size_t>(v) * w + u;
        frame.depth[i] = p.z;
        frame.flags[i] = kPixelValid;
        // Subsample the fit: every 7th valid point is plenty.
        if ((i % 7) == 0) {
          rx.push_back(p.x / p.z);
          pu.push_back(u);
          ry.push_back(p.y / p.z);
          pv.push_back(v);
        }
      }
    }
    CameraIntrinsics& c = frame.camera;
    if (!fit_axis(rx, pu, c.fx, c.cx) || !fit_axis(ry, pv, c.fy, c.cy))
      throw std::runtime_error(path + ": too few valid points to recover the camera intrinsics");
    c.min_range = 0.0;
    c.max_range = 1e9;
    return frame;
  }
  // Unorganized: project with the given intrinsics, keeping the nearest point per pixel.
  frame.camera = options.unorganized_camera;
  const CameraIntrinsics& c = frame.camera;
  frame.depth.assign(static_cast<std::size_t>(c.width) * c.height, 0.0f);
  frame.flags.assign(frame.depth.size(), kPixelNoReturn);
  for (const auto& p : cloud.points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || p.z <= 0) continue;
    const long u = std::lround(c.fx * p.x / p.z + c.cx), v = std::lround(c.fy * p.y / p.z + c.cy);
    if (u < 0 || v < 0 || u >= c.width || v >= c.height) continue;
    const std::size_t i = static_cast<std::size_t>(v) * c.width + static_cast<std::size_t>(u);
    if (frame.depth[i] == 0.0f || p.z < frame.depth[i]) {
      frame.depth[i] = p.z;
      frame.flags[i] = kPixelValid;
    }
  }
  return frame;
}

}  // namespace graspflow::sources
