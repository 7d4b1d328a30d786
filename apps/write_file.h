// Writing a whole text file from the CLI commands, with the error logged.
#pragma once

#include <spdlog/spdlog.h>

#include <fstream>
#include <string>

namespace graspflow::apps {

/// Writes (creates or replaces) `path`; false, with the error logged, when it cannot.
inline bool write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  out.close();
  if (!out) {
    spdlog::error("cannot write {}", path);
    return false;
  }
  return true;
}

}  // namespace graspflow::apps
