#include "io/fakenect_dump.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include <fmt/format.h>

namespace graspflow::sources {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t kDepthBytes = std::size_t{kKinectWidth} * kKinectHeight * 2;
constexpr std::size_t kTiltStateBytes = 12;  // sizeof(freenect_raw_tilt_state) on every ABI libfreenect supports

}  // namespace

double depth_from_raw(std::uint16_t raw) {
  if (raw >= kRawNoDepth) return 0.0;
  const double inverse = kRawOffset + kRawSlope * raw;
  return inverse > 0 ? 1.0 / inverse : 0.0;
}

std::uint16_t raw_from_depth(double z) {
  if (!(z > 0) || !std::isfinite(z)) return kRawNoDepth;
  const double raw = std::round((1.0 / z - kRawOffset) / kRawSlope);
  if (raw < 0) return 0;
  if (raw >= kRawNoDepth || depth_from_raw(static_cast<std::uint16_t>(raw)) <= 0) return kRawNoDepth;
  return static_cast<std::uint16_t>(raw);
}

FakenectWriter::FakenectWriter(const std::string& dir, double clock_hz) : dir_(dir), clock_hz_(clock_hz) {
  fs::create_directories(dir_);
  const fs::path index = fs::path(dir_) / "INDEX.txt";
  if (fs::exists(index)) throw std::runtime_error(index.string() + ": a dump is already there");
  index_.open(index, std::ios::binary);
  if (!index_) throw std::runtime_error(index.string() + ": cannot create");
}

void FakenectWriter::write_file(const std::string& name, const std::string& bytes) {
  const fs::path p = fs::path(dir_) / name;
  std::ofstream out(p, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.flush();
  if (!out) throw std::runtime_error(p.string() + ": write failed");
  index_ << name << "\n";
}

void FakenectWriter::add(double stamp, const std::vector<float>& depth,
                         const std::vector<std::int16_t>& accel_counts) {
  if (depth.size() != std::size_t{kKinectWidth} * kKinectHeight)
    throw std::invalid_argument(fmt::format("fakenect dumps hold {}x{} depth frames, not {} pixels",
                                            kKinectWidth, kKinectHeight, depth.size()));
  // The device clock wraps at 2^32 ticks, as a Kinect's does.
  const auto ticks = static_cast<std::uint32_t>(
      static_cast<std::uint64_t>(std::llround(stamp * clock_hz_)) & 0xffffffffu);
  if (!accel_counts.empty()) {
    std::string state(kTiltStateBytes, '\0');
    for (int k = 0; k < 3; ++k) {
      const std::int16_t c = accel_counts[static_cast<std::size_t>(k)];
      std::memcpy(&state[static_cast<std::size_t>(2 * k)], &c, 2);  // little-endian hosts only (x86, arm)
    }
    write_file(fmt::format("a-{:.6f}-{}-accel.dump", stamp, ticks), state);
  }
  std::string pgm = fmt::format("P5 {} {} 65535\n", kKinectWidth, kKinectHeight);
  const std::size_t header = pgm.size();
  pgm.resize(header + kDepthBytes);
  for (std::size_t i = 0; i < depth.size(); ++i) {
    const std::uint16_t raw = raw_from_depth(depth[i]);
    std::memcpy(&pgm[header + 2 * i], &raw, 2);
  }
  write_file(fmt::format("d-{:.6f}-{}-depth.pgm", stamp, ticks), pgm);
}

void FakenectWriter::finish() {
  index_.flush();
  if (!index_) throw std::runtime_error(dir_ + "/INDEX.txt: write failed");
  index_.close();
}

std::string fakenect_dump_problem(const std::string& dir) {
  if (!fs::is_directory(dir)) return dir + ": not a folder (a fakenect dump is a folder with INDEX.txt)";
  const fs::path index = fs::path(dir) / "INDEX.txt";
  std::ifstream in(index, std::ios::binary);
  if (!in) return index.string() + ": missing (a fakenect dump lists its files there)";
  std::string line;
  int n = 0, depth_frames = 0;
  while (std::getline(in, line)) {
    ++n;
    const std::string where = fmt::format("{}:{}", index.string(), n);
    char type = 0;
    double seconds = 0;
    unsigned ticks = 0;
    if (line.size() < 2 || std::sscanf(line.c_str(), "%c-%lf-%u-", &type, &seconds, &ticks) != 3 ||
        (type != 'd' && type != 'a' && type != 'r'))
      return where + ": '" + line + "' is not a fakenect file name (d-, a- or r-SECONDS-TIMESTAMP-...)";
    if (line.find('/') != std::string::npos || line.find("..") != std::string::npos)
      return where + ": '" + line + "' is not a file of the dump's own folder";
    const fs::path file = fs::path(dir) / line;
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) return where + ": " + file.string() + " is missing";
    const auto size = fs::file_size(file, ec);
    if (type == 'a' && size != kTiltStateBytes)
      return fmt::format("{}: {} holds {} bytes, an accelerometer state holds {}", where, file.string(), size,
                         kTiltStateBytes);
    if (type == 'd') {
      std::ifstream f(file, std::ios::binary);
      std::string header;
      std::getline(f, header);
      if (!f || size != header.size() + 1 + kDepthBytes)
        return fmt::format("{}: {} is not a 640x480 11-bit depth frame (a one-line header and {} bytes)",
                           where, file.string(), kDepthBytes);
      ++depth_frames;
    }
  }
  if (depth_frames == 0) return index.string() + ": lists no depth frame (d-...)";
  return "";
}

}  // namespace graspflow::sources
