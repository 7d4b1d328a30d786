// Shared by the libFuzzer targets: a per-process scratch folder under the
// temp dir and writing the input there, so readers that take paths see it.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "builtin/builtin.h"
#include "graspflow/graph.h"

namespace graspflow::fuzz {

/// Once per process: the built-in node library linked in, plug-ins off (a
/// graph file's `plugins:` would run code).
inline void init_builtins() {
  static const bool done = [] {
    (void)graspflow::nodes::builtin_library();
    graspflow::set_plugins_allowed(false);
    return true;
  }();
  (void)done;
}

inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("graspflow_fuzz_" + std::to_string(getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::string write_scratch(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const auto path = scratch() / name;
  std::ofstream(path, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return path.string();
}

inline std::string write_scratch(const std::string& name, const std::string& text) {
  return write_scratch(name, reinterpret_cast<const std::uint8_t*>(text.data()), text.size());
}

}  // namespace graspflow::fuzz
