#include "io/pcd_frame.h"

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <cctype>
#include <cstdint>
#include <fstream>
#include <sstream>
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

PcdHeader check_pcd_file(const std::string& path) {
  auto fail = [&](const std::string& why) { return std::runtime_error(path + ": " + why); };
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw fail("is a folder, not a PCD file");
  const auto file_size = fs::file_size(path, ec);
  if (ec) throw fail("cannot read (" + ec.message() + ")");
  if (file_size == 0) throw fail("empty file (0 bytes), not a PCD file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw fail("cannot open");
  PcdHeader h;
  std::vector<std::string> fields;
  std::vector<std::size_t> sizes, counts;
  std::vector<std::string> types;
  bool have_points = false, have_width = false, have_height = false;
  constexpr std::size_t kMaxHeaderBytes = 65536;
  std::string line;
  auto number = [&](const std::string& key, const std::string& text) {
    std::size_t used = 0;
    unsigned long long v = 0;
    try {
      v = std::stoull(text, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != text.size() || text.empty() || text[0] == '-')
      throw fail("header " + key + ": '" + text + "' is not a non-negative integer");
    return static_cast<std::size_t>(v);
  };
  while (true) {
    if (h.header_bytes > kMaxHeaderBytes) throw fail("no DATA line in the first 64 KiB: not a PCD file");
    if (!std::getline(in, line)) throw fail("the header ends before its DATA line (truncated, or not a PCD file)");
    h.header_bytes += line.size() + 1;
    // PCL 1.13 stops reading the header at a line that is a bare carriage
    // return (an empty line of a CRLF file) and then reads the cloud with no
    // size: a segfault on ascii data (found by fuzz_pcd, a 10-minute run).
    if (line == "\r")
      throw fail("a header line is a bare carriage return (an empty CRLF line); PCL's reader would stop "
                 "reading the header there");
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty() || line[0] == '#') continue;
    std::istringstream words(line);
    std::string key;
    words >> key;
    std::vector<std::string> values;
    for (std::string w; words >> w;) values.push_back(w);
    if (key == "VERSION" || key == "VIEWPOINT") continue;
    if (key == "FIELDS") {
      fields = values;
    } else if (key == "SIZE") {
      for (const auto& v : values) sizes.push_back(number("SIZE", v));
    } else if (key == "TYPE") {
      types = values;
    } else if (key == "COUNT") {
      for (const auto& v : values) counts.push_back(number("COUNT", v));
    } else if (key == "WIDTH" && values.size() == 1) {
      h.width = number("WIDTH", values[0]), have_width = true;
    } else if (key == "HEIGHT" && values.size() == 1) {
      h.height = number("HEIGHT", values[0]), have_height = true;
    } else if (key == "POINTS" && values.size() == 1) {
      h.points = number("POINTS", values[0]), have_points = true;
    } else if (key == "DATA" && values.size() == 1) {
      h.data = values[0];
      break;
    } else {
      std::string shown = line.substr(0, 40);
      for (char& ch : shown)
        if (!std::isprint(static_cast<unsigned char>(ch))) ch = '?';
      throw fail("not a PCD header line: '" + shown + "'");
    }
  }
  if (h.data != "ascii" && h.data != "binary" && h.data != "binary_compressed")
    throw fail("DATA '" + h.data + "' (expected ascii, binary or binary_compressed)");
  // PCL 1.13's reader goes on reading header lines after DATA: lines that
  // are empty, comments or VERSION are skipped, and one that begins with a
  // header keyword (by prefix) redefines the header, after which it reads
  // the cloud with sizes of garbage (found by fuzz_pcd: binary data starting
  // "COLUMNS" asked for 100 TB). Such a file is refused before PCL sees it.
  {
    const auto data_at = in.tellg();
    for (std::string next; std::getline(in, next);) {
      std::istringstream words(next);
      std::string key;
      words >> key;
      if (key.empty() || key[0] == '#' || key.rfind("VERSION", 0) == 0) continue;
      for (const char* k : {"FIELDS", "COLUMNS", "SIZE", "TYPE", "COUNT", "WIDTH", "HEIGHT",
                            "VIEWPOINT", "POINTS", "DATA"})
        if (key.rfind(k, 0) == 0)
          throw fail(std::string("the data after the DATA line begins like a header line ('") + k +
                     "...'); PCL's reader would take it for one and misread the cloud");
      break;
    }
    in.clear();
    in.seekg(data_at);
  }
  if (fields.empty()) throw fail("the header has no FIELDS");
  if (counts.empty()) counts.assign(fields.size(), 1);
  if (sizes.size() != fields.size() || types.size() != fields.size() || counts.size() != fields.size())
    throw fail("FIELDS, SIZE, TYPE and COUNT list different numbers of fields");
  for (const char* axis : {"x", "y", "z"}) {
    const auto it = std::find(fields.begin(), fields.end(), axis);
    if (it == fields.end()) throw fail(std::string("no '") + axis + "' field (FIELDS " + [&] {
      std::string all;
      for (const auto& f : fields) all += (all.empty() ? "" : " ") + f;
      return all;
    }() + "): not a cloud of 3D points");
    const auto k = static_cast<std::size_t>(it - fields.begin());
    if (types[k] != "F" || (sizes[k] != 4 && sizes[k] != 8) || counts[k] != 1)
      throw fail(std::string("field '") + axis + "' must be one float (TYPE F, SIZE 4 or 8, COUNT 1)");
  }
  for (std::size_t k = 0; k < fields.size(); ++k) {
    if (sizes[k] != 1 && sizes[k] != 2 && sizes[k] != 4 && sizes[k] != 8)
      throw fail("field '" + fields[k] + "': SIZE " + std::to_string(sizes[k]) + " (expected 1, 2, 4 or 8)");
    if (types[k] != "F" && types[k] != "I" && types[k] != "U")
      throw fail("field '" + fields[k] + "': TYPE " + types[k] + " (expected F, I or U)");
    // PCL 1.13 has no field type for other pairs and dereferences a null
    // reader on them (found by fuzz_pcd, a 10-minute run).
    if (types[k] == "F" && sizes[k] != 4 && sizes[k] != 8)
      throw fail("field '" + fields[k] + "': TYPE F with SIZE " + std::to_string(sizes[k]) +
                 " (a float is 4 or 8 bytes)");
    if (counts[k] == 0 || counts[k] > 1000000) throw fail("field '" + fields[k] + "': COUNT out of range");
    h.point_bytes += sizes[k] * counts[k];
  }
  if (!have_width) throw fail("the header has no WIDTH");
  if (!have_height) h.height = 1;
  if (!have_points) h.points = h.width * h.height;
  if (h.width == 0 || h.height == 0 || h.points == 0) throw fail("the cloud has no points (WIDTH, HEIGHT or POINTS is 0)");
  if (h.width > kMaxPcdBytes / h.height || h.points != h.width * h.height)
    throw fail("POINTS " + std::to_string(h.points) + " is not WIDTH x HEIGHT (" + std::to_string(h.width) +
               " x " + std::to_string(h.height) + ")");
  if (h.points > kMaxPcdBytes / h.point_bytes)
    throw fail("the header claims " + std::to_string(h.points) + " points of " + std::to_string(h.point_bytes) +
               " bytes, more than the reader's limit of " + std::to_string(kMaxPcdBytes >> 20) + " MiB");
  const std::size_t data_bytes = h.points * h.point_bytes;
  const std::size_t after = file_size - std::min<std::size_t>(file_size, h.header_bytes);
  if (h.data == "binary" && after < data_bytes)
    throw fail("truncated: the header promises " + std::to_string(data_bytes) + " bytes of points, the file holds " +
               std::to_string(after));
  if (h.data == "ascii") {
    // PCL 1.13 stops reading ascii data at a line that is empty or a bare
    // carriage return, and returns success with the rest of the cloud zeros
    // (found by fuzz_pcd): each of the first POINTS data lines must hold a point.
    in.clear();
    in.seekg(static_cast<std::streamoff>(h.header_bytes));
    std::size_t read = 0;
    for (std::string next; read < h.points && std::getline(in, next); ++read) {
      const bool cr = !next.empty() && next.back() == '\r';
      if (cr) next.pop_back();
      if (next.find_first_not_of(" \t") == std::string::npos)
        throw fail("ascii data line " + std::to_string(read + 1) + " (of " + std::to_string(h.points) +
                   " points) is empty" + (cr && next.empty() ? " (a bare carriage return)" : "") +
                   "; PCL's reader would stop there and leave the rest of the cloud zeros");
    }
    if (read < h.points)
      throw fail("truncated: the ascii data holds " + std::to_string(read) + " of the " +
                 std::to_string(h.points) + " points the header promises");
  }
  if (h.data == "binary_compressed") {
    std::uint32_t sizes2[2] = {0, 0};
    in.seekg(static_cast<std::streamoff>(h.header_bytes));
    if (!in.read(reinterpret_cast<char*>(sizes2), sizeof sizes2))
      throw fail("truncated: no compressed-size words after the header");
    if (sizes2[0] == 0 || sizes2[1] == 0) throw fail("compressed data of size 0");
    if (sizes2[1] != data_bytes)
      throw fail("uncompressed size " + std::to_string(sizes2[1]) + " does not match POINTS x point size (" +
                 std::to_string(data_bytes) + ")");
    if (after < 8 + static_cast<std::size_t>(sizes2[0]))
      throw fail("truncated: the compressed data needs " + std::to_string(sizes2[0]) + " bytes, the file holds " +
                 std::to_string(after - std::min<std::size_t>(after, 8)));
  }
  return h;
}

DepthFrame load_pcd_frame(const std::string& path, const PcdLoadOptions& options) {
  if (!fs::exists(path)) throw std::runtime_error(path + ": missing");
  check_pcd_file(path);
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
