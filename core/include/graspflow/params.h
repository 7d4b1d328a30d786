// Parameter structs and the visitor that reads, checks and documents them.
//
// A node's parameters are a plain struct with defaults and one `visit` call
// per field (name, reference, one-line doc, valid range):
//
//   struct Params {
//     double factor = 2.0;
//     int window = 5;
//     void visit(graspflow::ParamVisitor& v) {
//       v.field("factor", factor, "multiplier applied to the input",
//               graspflow::Limits::range(-1e6, 1e6));
//       v.field("window", window, "samples in the moving window",
//               graspflow::Limits::at_least(1));
//     }
//   };
//
// The same `visit` is used to apply YAML values (with type and range checks
// and errors naming file:line:column), to apply --set overrides, and to print
// the documentation of `graspflow nodes`.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace graspflow {

/// Valid values of one parameter. Empty means "any value of the type".
struct Limits {
  std::optional<double> min;
  std::optional<double> max;
  std::vector<std::string> choices;  ///< for strings: the allowed values

  static Limits range(double lo, double hi) { return Limits{lo, hi, {}}; }
  static Limits at_least(double lo) { return Limits{lo, std::nullopt, {}}; }
  static Limits at_most(double hi) { return Limits{std::nullopt, hi, {}}; }
  static Limits one_of(std::vector<std::string> values) {
    return Limits{std::nullopt, std::nullopt, std::move(values)};
  }
  /// Human-readable form, e.g. "[0, 1]", ">= 1", "one of {block, latest}".
  std::string describe() const;
};

/// Visits every field of a parameter struct. Implemented by the YAML reader,
/// the documentation printer and the JSON dumper inside core.
class ParamVisitor {
 public:
  virtual ~ParamVisitor() = default;
  virtual void field(std::string_view name, bool& value, std::string_view doc,
                     const Limits& limits = {}) = 0;
  virtual void field(std::string_view name, int& value, std::string_view doc,
                     const Limits& limits = {}) = 0;
  virtual void field(std::string_view name, std::int64_t& value, std::string_view doc,
                     const Limits& limits = {}) = 0;
  virtual void field(std::string_view name, double& value, std::string_view doc,
                     const Limits& limits = {}) = 0;
  virtual void field(std::string_view name, std::string& value, std::string_view doc,
                     const Limits& limits = {}) = 0;
  virtual void field(std::string_view name, std::vector<double>& value, std::string_view doc,
                     const Limits& limits = {}) = 0;
  virtual void field(std::string_view name, std::vector<std::string>& value,
                     std::string_view doc, const Limits& limits = {}) = 0;
  virtual void field(std::string_view name, std::array<double, 3>& value,
                     std::string_view doc, const Limits& limits = {}) = 0;
};

/// A struct with no parameters.
struct NoParams {
  void visit(ParamVisitor&) {}
};

template <class P>
concept ParamStruct = std::is_default_constructible_v<P> && requires(P p, ParamVisitor& v) {
  p.visit(v);
};

/// One documented parameter, as `graspflow nodes` prints it.
struct ParamDoc {
  std::string name;
  std::string type;           ///< "double", "int", "string", "[double]", ...
  std::string default_value;  ///< YAML text of the default
  std::string doc;
  std::string limits;         ///< Limits::describe(), may be empty
};

}  // namespace graspflow
