// PCD files from arbitrary bytes: the header check, then (if it passes) PCL's
// reader and the organized-cloud conversion.
#include <cstddef>
#include <cstdint>
#include <exception>

#include "fuzz_common.h"
#include "io/pcd_frame.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto path = graspflow::fuzz::write_scratch("in.pcd", data, size);
  try {
    (void)graspflow::sources::load_pcd_frame(path, {});
  } catch (const std::exception&) {
  }
  return 0;
}
