// Writing a whole text file from the CLI commands, with the error logged.
#pragma once

#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>

namespace graspflow::apps {

/// Writes (creates or replaces) `path`, creating its folder; false, with the
/// reason logged, when it cannot. A regular file is written to a temporary
/// file beside it and renamed into place, so a failed write leaves the old
/// file whole; anything else (/dev/stdout, a FIFO) is written in place.
inline bool write_file(const std::string& path, const std::string& text) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path target(path);
  const auto status = fs::status(target, ec);
  if (fs::is_directory(status)) {
    spdlog::error("cannot write {}: it is a folder", path);
    return false;
  }
  const bool in_place = fs::exists(status) && !fs::is_regular_file(status);
  if (!in_place && target.has_parent_path()) {
    fs::create_directories(target.parent_path(), ec);
    if (ec) {
      spdlog::error("cannot write {}: cannot create its folder: {}", path, ec.message());
      return false;
    }
  }
  const std::string temp = in_place ? path : path + ".partial-" + std::to_string(::getpid());
  std::FILE* f = std::fopen(temp.c_str(), "w");
  if (f == nullptr) {
    spdlog::error("cannot write {}: {}", path, std::strerror(errno));
    return false;
  }
  const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  const int write_errno = errno;
  const bool closed = std::fclose(f) == 0;
  if (!written || !closed) {
    spdlog::error("cannot write {}: {}", path, std::strerror(written ? errno : write_errno));
    if (!in_place) std::remove(temp.c_str());
    return false;
  }
  if (!in_place && std::rename(temp.c_str(), path.c_str()) != 0) {
    spdlog::error("cannot write {}: {}", path, std::strerror(errno));
    std::remove(temp.c_str());
    return false;
  }
  return true;
}

}  // namespace graspflow::apps
