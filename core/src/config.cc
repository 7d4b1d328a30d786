#include "graspflow/config.h"

#include <filesystem>

#include "internal.h"

namespace graspflow {

namespace {
std::string format_all(const std::vector<Diagnostic>& diagnostics) {
  std::string out;
  for (const auto& d : diagnostics) out += (out.empty() ? "" : "\n") + d.format();
  return out;
}
}  // namespace

ConfigError::ConfigError(std::vector<Diagnostic> diagnostics)
    : std::runtime_error(format_all(diagnostics)), diagnostics_(std::move(diagnostics)) {}

struct ConfigSection::Impl {
  YAML::Node node;
  std::string file;
  std::string what;  ///< "camera", "camera: noise", ...
  std::shared_ptr<std::vector<Diagnostic>> diagnostics;
};

void ConfigSection::read_fields(const std::function<void(ParamVisitor&)>& visit,
                                const std::vector<std::string>& nested) const {
  if (!impl_->node || !impl_->node.IsMap()) return;
  auto values = detail::param_values(impl_->node, impl_->file, impl_->diagnostics.get(), "",
                                     /*unknown_at_key=*/true);
  for (const auto& key : nested) values.erase(key);
  // file:line:column says where; the message says what.
  detail::YamlParamReader reader(std::move(values), "", *impl_->diagnostics, "key");
  visit(reader);
  // Nested keys are valid names too (for "did you mean" and the list of keys).
  reader.also_valid(nested);
  reader.finish();
}

bool ConfigSection::has(const std::string& key) const {
  return impl_->node && impl_->node.IsMap() && impl_->node[key];
}

bool ConfigSection::is_scalar(const std::string& key) const { return has(key) && impl_->node[key].IsScalar(); }

std::optional<ConfigSection> ConfigSection::section(const std::string& key) const {
  if (!has(key)) return std::nullopt;
  const YAML::Node n = impl_->node[key];
  if (!n.IsMap()) {
    error(key, "'" + key + "' must be a mapping");
    return std::nullopt;
  }
  return ConfigSection(std::make_shared<Impl>(
      Impl{n, impl_->file, impl_->what + ": " + key, impl_->diagnostics}));
}

std::vector<ConfigSection> ConfigSection::list(const std::string& key) const {
  std::vector<ConfigSection> out;
  if (!has(key)) return out;
  const YAML::Node n = impl_->node[key];
  if (!n.IsSequence()) {
    error(key, "'" + key + "' must be a list");
    return out;
  }
  for (std::size_t i = 0; i < n.size(); ++i) {
    if (!n[i].IsMap()) {
      impl_->diagnostics->push_back({detail::location_of(n[i], impl_->file), "",
                                     "each entry of '" + key + "' must be a mapping"});
      continue;
    }
    out.push_back(ConfigSection(std::make_shared<Impl>(Impl{
        n[i], impl_->file, impl_->what + ": " + key + "[" + std::to_string(i) + "]",
        impl_->diagnostics})));
  }
  return out;
}

std::string ConfigSection::text(const std::string& key, const std::string& fallback) const {
  if (!has(key)) return fallback;
  const YAML::Node n = impl_->node[key];
  if (!n.IsScalar()) {
    error(key, "'" + key + "' must be a single value");
    return fallback;
  }
  return n.Scalar();
}

SourceLocation ConfigSection::where(const std::string& key) const {
  if (!key.empty() && has(key)) return detail::location_of(impl_->node[key], impl_->file);
  if (impl_->node) return detail::location_of(impl_->node, impl_->file);
  return SourceLocation{impl_->file, 0, 0};
}

void ConfigSection::error(const std::string& key, const std::string& message) const {
  impl_->diagnostics->push_back({where(key), "", message});
}

const std::string& ConfigSection::file() const { return impl_->file; }

ConfigFile::ConfigFile(const std::string& path, const std::string& what) {
  auto diagnostics = std::make_shared<std::vector<Diagnostic>>();
  YAML::Node node;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    diagnostics->push_back({SourceLocation{path, 0, 0}, "", "cannot open " + what + " file: no such file"});
  } else if (std::filesystem::is_directory(path, ec)) {
    diagnostics->push_back({SourceLocation{path, 0, 0}, "", "is a folder, not a " + what + " file"});
  } else if (auto parsed = detail::parse_yaml(path, *diagnostics)) {
    node = *parsed;
    if (!node.IsMap()) {
      diagnostics->push_back({SourceLocation{path, 1, 1}, "", "a " + what + " file must be a mapping"});
      node = YAML::Node();
    }
  }
  root_ = std::make_shared<ConfigSection::Impl>(
      ConfigSection::Impl{node, path, what, std::move(diagnostics)});
}

ConfigSection ConfigFile::root() const { return ConfigSection(root_); }
bool ConfigFile::ok() const { return root_->diagnostics->empty(); }
const std::vector<Diagnostic>& ConfigFile::diagnostics() const { return *root_->diagnostics; }
void ConfigFile::check() const {
  if (!ok()) throw ConfigError(*root_->diagnostics);
}

}  // namespace graspflow
