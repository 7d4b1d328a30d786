// Scene files (configs/scenes/*.yaml) from arbitrary bytes.
#include <cstddef>
#include <cstdint>
#include <exception>

#include "fuzz_common.h"
#include "sim/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = graspflow::fuzz::write_scratch("scene.yaml", data, size);
  try {
    (void)graspflow::sources::load_scene(path);
  } catch (const std::exception&) {
  }
  return 0;
}
