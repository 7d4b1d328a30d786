// Where tests write: a folder of this test process under the system temp
// dir, so that two test runs on one machine (two checkouts, a CI run beside a
// developer's) never write the same files. Removed when the process ends.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

namespace graspflow::test {

inline const std::filesystem::path& test_root() {
  struct Root {
    std::filesystem::path path = std::filesystem::temp_directory_path() /
                                 ("graspflow_test_" + std::to_string(::getpid()));
    Root() { std::filesystem::create_directories(path); }
    ~Root() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Root root;
  return root.path;
}

/// test_root() / name (not created: callers make the folders or files they need).
inline std::filesystem::path temp_path(const std::string& name) { return test_root() / name; }

/// An empty folder test_root() / name: whatever an earlier test left there
/// is removed first.
inline std::filesystem::path fresh_temp_dir(const std::string& name) {
  const std::filesystem::path dir = temp_path(name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace graspflow::test
