// Small helpers to read config files (cameras, scenes) with errors that name
// file:line:column.
#pragma once

#include <yaml-cpp/yaml.h>

#include <array>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace graspflow::sources {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline std::string where(const YAML::Node& n, const std::string& file) {
  const YAML::Mark m = n.Mark();
  if (m.is_null()) return file;
  return file + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
}

/// Resolves a relative config path ("configs/scenes/x.yaml"): as given (from the
/// working directory), else under $GRASPFLOW_DATA_DIR, else under the source
/// tree and the installed share/graspflow folder this build knows of.
std::string resolve_data_path(const std::string& path);

/// Loads a YAML file; syntax errors and missing files become ConfigError.
inline YAML::Node load_yaml_file(const std::string& path, const char* what) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw ConfigError(path + ": is a folder, not a " + std::string(what) + " file");
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::BadFile&) {
    throw ConfigError(path + ": cannot open " + what + " file");
  } catch (const YAML::ParserException& e) {
    throw ConfigError(path + ":" + std::to_string(e.mark.line + 1) + ":" +
                      std::to_string(e.mark.column + 1) + ": YAML syntax error: " + e.msg);
  }
}

template <class T>
T read_value(const YAML::Node& map, const char* key, const T& fallback, const std::string& file) {
  const YAML::Node n = map[key];
  if (!n) return fallback;
  try {
    return n.as<T>();
  } catch (const YAML::Exception&) {
    throw ConfigError(where(n, file) + ": '" + key + "' has the wrong type");
  }
}

inline std::array<double, 3> read_vec3(const YAML::Node& map, const char* key,
                                       const std::array<double, 3>& fallback,
                                       const std::string& file) {
  const YAML::Node n = map[key];
  if (!n) return fallback;
  const auto v = read_value<std::vector<double>>(map, key, {}, file);
  if (v.size() != 3) throw ConfigError(where(n, file) + ": '" + key + "' needs 3 numbers");
  return {v[0], v[1], v[2]};
}

/// Rejects keys not in `allowed`, naming the first unknown one.
inline void check_keys(const YAML::Node& map, const std::vector<std::string>& allowed,
                       const std::string& file, const std::string& what) {
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>("");
    bool ok = false;
    for (const auto& a : allowed) ok |= a == key;
    if (!ok) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw ConfigError(where(kv.first, file) + ": unknown key '" + key + "' in " + what +
                        "; valid keys: " + list);
    }
  }
}

}  // namespace graspflow::sources
