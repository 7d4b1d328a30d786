// Config files (cameras, scenes, evaluation suites) read with the same
// parameter visitor as node parameters, so they get the graph files'
// diagnostics: every unknown key (with "did you mean"), wrong type and value
// out of range, each with file:line:column, all reported together.
//
//   graspflow::ConfigFile file(path, "camera");
//   graspflow::ConfigSection root = file.root();
//   CameraFields f;
//   root.read(f, {"noise"});                       // fields; "noise" is a section
//   if (auto noise = root.section("noise")) noise->read(f.noise);
//   if (f.max_range <= f.min_range) root.error("max_range", "must exceed min_range");
//   file.check();                                  // throws ConfigError with every problem
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "graspflow/diagnostics.h"
#include "graspflow/params.h"

namespace graspflow {

/// A config file (or a value in it) is wrong; diagnostics() has every problem
/// found when it came from a ConfigFile, what() all of them, one per line.
class ConfigError : public std::runtime_error {
 public:
  explicit ConfigError(const std::string& message) : std::runtime_error(message) {}
  explicit ConfigError(std::vector<Diagnostic> diagnostics);
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

/// One mapping in a config file.
class ConfigSection {
 public:
  /// Reads this mapping's fields into `params` through its visit(): every key
  /// must be a field, or be listed in `nested` (sections and lists read
  /// separately).
  template <ParamStruct P>
  void read(P& params, const std::vector<std::string>& nested = {}) const {
    read_fields([&](ParamVisitor& v) { params.visit(v); }, nested);
  }
  void read_fields(const std::function<void(ParamVisitor&)>& visit,
                   const std::vector<std::string>& nested = {}) const;

  bool has(const std::string& key) const;
  /// Present and a single value (not a list or mapping).
  bool is_scalar(const std::string& key) const;
  /// The mapping under `key`; nullopt when absent (an error when not a mapping).
  std::optional<ConfigSection> section(const std::string& key) const;
  /// The mappings of the list under `key`; empty when absent (an error when
  /// it is not a list of mappings).
  std::vector<ConfigSection> list(const std::string& key) const;
  /// A scalar's text (a dispatch key such as an object's `type`); `fallback`
  /// when absent.
  std::string text(const std::string& key, const std::string& fallback = "") const;
  /// Where `key` (or, for "", this mapping) was written.
  SourceLocation where(const std::string& key = "") const;
  /// Records a problem at `key` (or at this mapping); reading goes on.
  void error(const std::string& key, const std::string& message) const;
  const std::string& file() const;

 private:
  friend class ConfigFile;
  struct Impl;
  explicit ConfigSection(std::shared_ptr<Impl> impl) : impl_(std::move(impl)) {}
  std::shared_ptr<Impl> impl_;
};

/// A YAML config file. Never throws on bad content: problems are collected
/// and check() throws them all at once.
class ConfigFile {
 public:
  /// `what` names the kind of file in messages ("camera", "scene", ...).
  ConfigFile(const std::string& path, const std::string& what);
  /// The top-level mapping (empty when the file could not be read).
  ConfigSection root() const;
  bool ok() const;
  const std::vector<Diagnostic>& diagnostics() const;
  /// Throws ConfigError with every problem found so far, if any.
  void check() const;

 private:
  std::shared_ptr<ConfigSection::Impl> root_;
};

}  // namespace graspflow
