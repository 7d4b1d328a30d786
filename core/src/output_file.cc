#include "graspflow/output_file.h"

#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace graspflow {

namespace fs = std::filesystem;

namespace {
// A temporary name of its own for every file (process id, instance count).
std::string partial_name(const std::string& path) {
  static std::atomic<int> count{0};
  return path + ".partial-" + std::to_string(::getpid()) + "-" + std::to_string(count++);
}

std::runtime_error failure(const std::string& path, const std::string& why) {
  return std::runtime_error("cannot write " + path + ": " + why);
}
}  // namespace

OutputFile::OutputFile(std::string path, bool in_place) : path_(std::move(path)) {
  std::error_code ec;
  const auto status = fs::status(path_, ec);
  if (fs::is_directory(status)) throw failure(path_, "it is a folder");
  special_ = fs::exists(status) && !fs::is_regular_file(status);
  in_place_ = in_place || special_;
  temp_ = partial_name(path_);
  const fs::path parent = fs::path(path_).parent_path();
  if (!parent.empty()) {
    try {
      check_folder_creatable(parent.string());
    } catch (const std::runtime_error& e) {
      throw failure(path_, e.what());
    }
  }
}

void check_folder_creatable(const std::string& folder) {
  // Only looks: the nearest part of the path that exists must be a folder we
  // may write into (the rest is created when the run starts).
  std::error_code ec;
  fs::path p = fs::absolute(folder, ec);
  if (ec) throw std::runtime_error("folder " + folder + ": " + ec.message());
  while (!p.empty() && !fs::exists(p, ec)) {
    if (p == p.parent_path()) break;
    p = p.parent_path();
  }
  if (!fs::is_directory(p, ec)) throw std::runtime_error("folder " + folder + ": " + p.string() + " is not a folder");
  if (::access(p.c_str(), W_OK | X_OK) != 0)
    throw std::runtime_error("folder " + folder + ": cannot write into " + p.string() + ": " + std::strerror(errno));
}

void create_folder(const std::string& folder) {
  std::error_code ec;
  if (folder.empty() || fs::is_directory(folder, ec)) return;
  fs::create_directories(folder, ec);
  if (ec) throw std::runtime_error("cannot create folder " + folder + ": " + ec.message());
}

void OutputFile::prepare() const {
  if (special_) return;
  try {
    create_folder(fs::path(path_).parent_path().string());
  } catch (const std::runtime_error& e) {
    throw failure(path_, e.what());
  }
  check_writable();
}

OutputFile::~OutputFile() {
  if (file_ == nullptr) return;
  std::fclose(file_);
  if (!in_place_) std::remove(temp_.c_str());
}

void OutputFile::check_writable() const {
  if (special_) return;  // opening a FIFO here would wait for its reader
  std::FILE* probe = std::fopen(temp_.c_str(), "w");
  if (probe == nullptr) throw failure(path_, std::strerror(errno));
  std::fclose(probe);
  std::remove(temp_.c_str());
}

void OutputFile::open() {
  create_folder(fs::path(path_).parent_path().string());
  file_ = std::fopen(in_place_ ? path_.c_str() : temp_.c_str(), "w");
  if (file_ == nullptr) throw failure(path_, std::strerror(errno));
}

void OutputFile::write(const std::string& text) {
  if (file_ == nullptr) open();
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size()) throw failure(path_, std::strerror(errno));
}

void OutputFile::flush() {
  if (file_ != nullptr && std::fflush(file_) != 0) throw failure(path_, std::strerror(errno));
}

void OutputFile::commit() {
  if (file_ == nullptr) open();  // nothing written: an empty file
  const bool closed = std::fclose(file_) == 0;
  const int why = errno;
  file_ = nullptr;
  if (!closed) {
    if (!in_place_) std::remove(temp_.c_str());
    throw failure(path_, std::strerror(why));
  }
  if (!in_place_ && std::rename(temp_.c_str(), path_.c_str()) != 0) {
    const int rename_errno = errno;
    std::remove(temp_.c_str());
    throw failure(path_, std::strerror(rename_errno));
  }
}

}  // namespace graspflow
