// 16-bit PNG depth images from arbitrary bytes.
#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "fuzz_common.h"
#include "io/png16.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = graspflow::fuzz::write_scratch("in.png", data, size);
  try {
    (void)graspflow::sources::read_png16(path);
  } catch (const std::runtime_error&) {
  }
  return 0;
}
