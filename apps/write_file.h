// Writing a whole text file from the CLI commands, with the error logged.
#pragma once

#include <spdlog/spdlog.h>

#include <exception>
#include <string>

#include "graspflow/output_file.h"

namespace graspflow::apps {

/// Writes (creates or replaces) `path`, creating its folder; false, with the
/// reason logged, when it cannot. An existing file is replaced only once the
/// new one is whole (graspflow::OutputFile).
inline bool write_file(const std::string& path, const std::string& text) {
  try {
    OutputFile out(path);
    out.write(text);
    out.commit();
    return true;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return false;
  }
}

}  // namespace graspflow::apps
