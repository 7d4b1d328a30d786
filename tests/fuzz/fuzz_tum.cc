// The TUM reader: depth.txt, accelerometer.txt and camera.yaml from arbitrary
// bytes (split at "\n---\n" into those three), then the first frames read.
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>
#include <vector>

#include "fuzz_common.h"
#include "io/png16.h"
#include "io/tum_sequence.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> parts;
  std::size_t at = 0;
  while (parts.size() < 2) {
    const auto cut = input.find("\n---\n", at);
    if (cut == std::string::npos) break;
    parts.push_back(input.substr(at, cut - at));
    at = cut + 5;
  }
  parts.push_back(input.substr(at));
  parts.resize(3);
  namespace fs = std::filesystem;
  const fs::path dir = graspflow::fuzz::scratch() / "seq";
  static const bool init = [&] {
    fs::create_directories(dir / "depth");
    graspflow::sources::Gray16Image img{8, 6, std::vector<std::uint16_t>(48, 2500)};
    graspflow::sources::write_png16((dir / "depth" / "0.png").string(), img);
    return true;
  }();
  (void)init;
  graspflow::fuzz::write_scratch("seq/depth.txt", parts[0]);
  graspflow::fuzz::write_scratch("seq/accelerometer.txt", parts[1]);
  graspflow::fuzz::write_scratch("seq/camera.yaml", parts[2]);
  graspflow::CameraIntrinsics fallback;
  fallback.width = 8, fallback.height = 6, fallback.fx = fallback.fy = 5, fallback.cx = 4, fallback.cy = 3;
  try {
    const auto seq = graspflow::sources::open_tum(dir.string(), fallback, 5000.0);
    for (std::size_t i = 0; i < seq.depth.size() && i < 3; ++i) {
      try {
        (void)graspflow::sources::read_tum_depth(seq, i);
        (void)graspflow::sources::tum_imu_at(seq, seq.depth[i].stamp, 0.05);
      } catch (const std::exception&) {
      }
    }
  } catch (const std::exception&) {
  }
  return 0;
}
