#include <cmath>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "internal.h"

namespace graspflow {

std::string Limits::describe() const {
  if (!choices.empty()) return "one of {" + join(choices) + "}";
  if (min && max) return fmt::format("[{}, {}]", *min, *max);
  if (min) return fmt::format(">= {}", *min);
  if (max) return fmt::format("<= {}", *max);
  return "";
}

namespace detail {

SourceLocation location_of(const YAML::Node& node, const std::string& file) {
  const YAML::Mark mark = node.Mark();
  if (mark.is_null()) return SourceLocation{file, 0, 0};
  return SourceLocation{file, mark.line + 1, mark.column + 1};
}

std::map<std::string, YamlParamReader::Value> param_values(const YAML::Node& map,
                                                           const std::string& file,
                                                           std::vector<Diagnostic>* diagnostics,
                                                           const std::string& node, bool unknown_at_key) {
  std::map<std::string, YamlParamReader::Value> values;
  std::map<std::string, SourceLocation> first_key;  // where each key was first written
  for (const auto& kv : map) {
    const std::string key = kv.first.as<std::string>("");
    const SourceLocation key_where = location_of(kv.first, file);
    auto [first, inserted] = first_key.try_emplace(key, key_where);
    if (!inserted && diagnostics != nullptr)  // YAML keeps the last silently; say so
      diagnostics->push_back({key_where, node,
                              "duplicate key '" + key + "' (first at " + first->second.str() +
                                  "): keys must be unique"});
    values[key] = {kv.second, location_of(kv.second, file),
                   unknown_at_key ? key_where : SourceLocation{}};
  }
  return values;
}

namespace {

bool in_limits(double v, const Limits& l) {
  if (l.min && v < *l.min) return false;
  if (l.max && v > *l.max) return false;
  return true;
}

std::string scalar_text(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a sequence";
  if (n.IsMap()) return "a mapping";
  return "null";
}

// Converts one YAML value to T; returns false when it is not a T.
bool convert(const YAML::Node& n, bool& out) {
  if (!n.IsScalar()) return false;
  const std::string& s = n.Scalar();
  if (s == "true" || s == "True" || s == "TRUE") return out = true, true;
  if (s == "false" || s == "False" || s == "FALSE") return out = false, true;
  return false;
}
bool convert(const YAML::Node& n, std::int64_t& out) {
  if (!n.IsScalar()) return false;
  const std::string& s = n.Scalar();
  std::size_t used = 0;
  try {
    out = std::stoll(s, &used, 10);  // decimal: "010" is 10, as in YAML 1.2, not octal 8
  } catch (const std::exception&) {
    return false;
  }
  return used == s.size();
}
bool convert(const YAML::Node& n, int& out) {
  std::int64_t wide = 0;
  if (!convert(n, wide) || wide < INT32_MIN || wide > INT32_MAX) return false;
  out = static_cast<int>(wide);
  return true;
}
bool convert(const YAML::Node& n, double& out) {
  if (!n.IsScalar()) return false;
  const std::string& s = n.Scalar();
  if (s == ".inf" || s == ".Inf") return out = INFINITY, true;
  if (s == "-.inf" || s == "-.Inf") return out = -INFINITY, true;
  std::size_t used = 0;
  try {
    out = std::stod(s, &used);
  } catch (const std::exception&) {
    return false;
  }
  return used == s.size() && !std::isnan(out);
}
bool convert(const YAML::Node& n, std::string& out) {
  if (!n.IsScalar()) return false;
  out = n.Scalar();
  return true;
}
template <class E>
bool convert_seq(const YAML::Node& n, std::vector<E>& out) {
  if (!n.IsSequence()) return false;
  std::vector<E> values;
  for (const auto& item : n) {
    E e{};
    if (!convert(item, e)) return false;
    values.push_back(std::move(e));
  }
  out = std::move(values);
  return true;
}
bool convert(const YAML::Node& n, std::vector<double>& out) { return convert_seq(n, out); }
bool convert(const YAML::Node& n, std::vector<std::string>& out) { return convert_seq(n, out); }
bool convert(const YAML::Node& n, std::array<double, 3>& out) {
  std::vector<double> v;
  if (!convert_seq(n, v) || v.size() != 3) return false;
  std::copy(v.begin(), v.end(), out.begin());
  return true;
}

// Range / choice check, reporting the first violating element.
std::string check_limits(bool, const Limits&) { return ""; }
std::string check_limits(double v, const Limits& l) {
  // NaN compares false with every bound: refuse it explicitly; an infinity is
  // refused where the value has a bound at all.
  if (std::isnan(v)) return "NaN is not a value";
  if (std::isinf(v) && (l.min || l.max)) return fmt::format("{} is not finite; range {}", v, l.describe());
  return in_limits(v, l) ? "" : fmt::format("{} is out of range {}", v, l.describe());
}
std::string check_limits(int v, const Limits& l) { return check_limits(double(v), l); }
std::string check_limits(std::int64_t v, const Limits& l) {
  return in_limits(static_cast<double>(v), l) ? ""
                                              : fmt::format("{} is out of range {}", v, l.describe());
}
std::string check_limits(const std::string& v, const Limits& l) {
  if (l.choices.empty()) return "";
  for (const auto& c : l.choices)
    if (c == v) return "";
  std::string msg = "'" + v + "' is not " + l.describe();
  const std::string guess = did_you_mean(v, l.choices);
  if (!guess.empty()) msg += " (did you mean '" + guess + "'?)";
  return msg;
}
template <class E>
std::string check_limits(const std::vector<E>& v, const Limits& l) {
  for (const auto& e : v) {
    std::string m = check_limits(e, l);
    if (!m.empty()) return m;
  }
  return "";
}
std::string check_limits(const std::array<double, 3>& v, const Limits& l) {
  return check_limits(std::vector<double>(v.begin(), v.end()), l);
}

std::string to_text(bool v) { return v ? "true" : "false"; }
std::string to_text(int v) { return std::to_string(v); }
std::string to_text(std::int64_t v) { return std::to_string(v); }
std::string to_text(double v) { return fmt::format("{}", v); }
std::string to_text(const std::string& v) { return v.empty() ? "\"\"" : v; }
std::string to_text(const std::vector<double>& v) { return fmt::format("[{}]", fmt::join(v, ", ")); }
std::string to_text(const std::vector<std::string>& v) { return "[" + join(v) + "]"; }
std::string to_text(const std::array<double, 3>& v) { return fmt::format("[{}]", fmt::join(v, ", ")); }

}  // namespace

YamlParamReader::YamlParamReader(std::map<std::string, Value> values, std::string node_id,
                                 std::vector<Diagnostic>& diagnostics, std::string noun,
                                 std::string context)
    : values_(std::move(values)),
      node_id_(std::move(node_id)),
      diagnostics_(diagnostics),
      noun_(std::move(noun)),
      context_(std::move(context)) {}

void YamlParamReader::error(const SourceLocation& where, const std::string& message) {
  diagnostics_.push_back({where, node_id_, context_.empty() ? message : context_ + ": " + message});
  ++errors_;
}

template <class T>
void YamlParamReader::read(std::string_view name, T& value, const Limits& limits,
                           const char* type_name) {
  const std::string key(name);
  known_.push_back(key);
  auto it = values_.find(key);
  if (it == values_.end()) return;
  const Value& v = it->second;
  T parsed{};
  if (!convert(v.node, parsed)) {
    error(v.where, fmt::format("{} '{}' expects {}, got {}", noun_, key, type_name,
                               scalar_text(v.node)));
  } else if (std::string bad = check_limits(parsed, limits); !bad.empty()) {
    error(v.where, fmt::format("{} '{}': {}", noun_, key, bad));
  } else {
    value = std::move(parsed);
  }
  values_.erase(it);
}

void YamlParamReader::finish() {
  for (const auto& [key, v] : values_) {
    std::string msg = "unknown " + noun_ + " '" + key + "'";
    const std::string guess = did_you_mean(key, known_);
    if (!guess.empty()) msg += " (did you mean '" + guess + "'?)";
    msg += known_.empty() ? (noun_ == "parameter" ? "; this node takes no parameters" : "; none are valid here")
                          : "; valid " + noun_ + "s: " + join(known_);
    error(v.key_where.line > 0 ? v.key_where : v.where, msg);
  }
  values_.clear();
}

#define GRASPFLOW_READER_FIELD(T, NAME)                                                  \
  void YamlParamReader::field(std::string_view name, T& value, std::string_view,         \
                              const Limits& l) {                                         \
    read(name, value, l, NAME);                                                          \
  }                                                                                      \
  void ParamDocCollector::field(std::string_view name, T& value, std::string_view doc,   \
                                const Limits& l) {                                       \
    docs.push_back({std::string(name), NAME, to_text(value), std::string(doc), l.describe()}); \
  }
GRASPFLOW_READER_FIELD(bool, "bool")
GRASPFLOW_READER_FIELD(int, "int")
GRASPFLOW_READER_FIELD(std::int64_t, "int64")
GRASPFLOW_READER_FIELD(double, "double")
GRASPFLOW_READER_FIELD(std::string, "string")
GRASPFLOW_READER_FIELD(std::vector<double>, "[double]")
GRASPFLOW_READER_FIELD(std::vector<std::string>, "[string]")
using Double3 = std::array<double, 3>;
GRASPFLOW_READER_FIELD(Double3, "[double x3]")
#undef GRASPFLOW_READER_FIELD

}  // namespace detail
}  // namespace graspflow
