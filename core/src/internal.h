// Internal structures shared by the loader, the builder and the executor.
#pragma once

#include <yaml-cpp/yaml.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "graspflow/diagnostics.h"
#include "graspflow/graph.h"
#include "graspflow/node.h"
#include "graspflow/params.h"

namespace graspflow::detail {

using Clock = std::chrono::steady_clock;
inline std::int64_t now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch())
      .count();
}

// ---------------------------------------------------------------- runtime

struct BoundPort {
  const char* key = nullptr;
  std::string name;
  int slot = -1;  ///< -1: unconnected (or merged)
  /// A merged branch output: the first of these slots that holds a value.
  std::vector<int> merged;
};

struct PortBinding {
  std::vector<BoundPort> inputs;
  std::vector<BoundPort> outputs;
};

enum class RunState : std::uint8_t { kNotRun = 0, kRan, kSkipped, kFailed };

struct NodeTiming {
  std::int64_t ready_ns = 0;
  std::int64_t start_ns = 0;
  std::int64_t end_ns = 0;
  RunState state = RunState::kNotRun;
};

/// One frame travelling through the graph.
struct FrameState {
  std::uint64_t seq = 0;
  std::uint64_t admitted = 0;  ///< admission order (policy latest: frames dropped have none)
  double stamp = 0.0;
  std::int64_t created_ns = 0;
  std::int64_t admitted_ns = 0;  ///< let into the graph: the source's successors may start
  std::int64_t done_ns = 0;
  std::vector<std::shared_ptr<const void>> slots;
  std::unique_ptr<std::atomic<int>[]> pending;  ///< per node: arrivals still awaited
  std::atomic<int> outstanding{0};              ///< active node runs not finished
  std::vector<NodeTiming> timings;              ///< per node
  /// Per serial node behind the gate: the frame's place among the frames that
  /// reach it (numbered by the gate, which runs in frame order then).
  std::vector<std::uint64_t> order;
  int choice = -1;                              ///< the branch that runs; -1 = none / no gate
  int decided = -1;                             ///< the gate's decision (a held mode may run no branch)
  double confidence = 0.0;                      ///< of `decided`, this frame (0 when its rule did not apply)
  int raw = -1;                                 ///< this frame's decision alone, before switching
  double raw_confidence = 0.0;
  bool dropped = false;
  std::atomic<bool> failed{false};
  std::mutex failure_mutex;
  std::string failed_node;
  std::string error;

  void fail(const std::string& node, const std::string& message) {
    std::lock_guard lock(failure_mutex);
    if (!failed.load()) {
      failed_node = node;
      error = message;
      failed.store(true);
    }
  }
};

// ---------------------------------------------------------------- params

/// Applies a YAML mapping to a parameter struct, reporting every problem.
class YamlParamReader final : public ParamVisitor {
 public:
  struct Value {
    YAML::Node node;
    SourceLocation where;      ///< of the value: type and range errors
    SourceLocation key_where;  ///< of the key, when known: unknown-key errors (else `where`)
  };
  /// `values` maps parameter name to (YAML value, where it was written).
  /// `noun`: what a key is called in messages ("parameter", config files: "key");
  /// `context`: prefixed to messages (config files: "camera: noise").
  YamlParamReader(std::map<std::string, Value> values, std::string node_id,
                  std::vector<Diagnostic>& diagnostics, std::string noun = "parameter",
                  std::string context = "");

  void field(std::string_view name, bool& value, std::string_view doc, const Limits& l) override;
  void field(std::string_view name, int& value, std::string_view doc, const Limits& l) override;
  void field(std::string_view name, std::int64_t& value, std::string_view doc,
             const Limits& l) override;
  void field(std::string_view name, double& value, std::string_view doc, const Limits& l) override;
  void field(std::string_view name, std::string& value, std::string_view doc,
             const Limits& l) override;
  void field(std::string_view name, std::vector<double>& value, std::string_view doc,
             const Limits& l) override;
  void field(std::string_view name, std::vector<std::string>& value, std::string_view doc,
             const Limits& l) override;
  void field(std::string_view name, std::array<double, 3>& value, std::string_view doc,
             const Limits& l) override;

  /// Reports keys no field consumed; call after visiting.
  void finish();
  /// Names that are valid though no field visited them (config sections).
  void also_valid(const std::vector<std::string>& names) {
    known_.insert(known_.end(), names.begin(), names.end());
  }
  bool ok() const { return errors_ == 0; }

 private:
  template <class T>
  void read(std::string_view name, T& value, const Limits& limits, const char* type_name);
  void error(const SourceLocation& where, const std::string& message);

  std::map<std::string, Value> values_;
  std::vector<std::string> known_;
  std::string node_id_;
  std::vector<Diagnostic>& diagnostics_;
  std::string noun_;
  std::string context_;
  int errors_ = 0;
};

/// Collects the documentation of a parameter struct.
class ParamDocCollector final : public ParamVisitor {
 public:
  std::vector<ParamDoc> docs;
  void field(std::string_view name, bool& value, std::string_view doc, const Limits& l) override;
  void field(std::string_view name, int& value, std::string_view doc, const Limits& l) override;
  void field(std::string_view name, std::int64_t& value, std::string_view doc,
             const Limits& l) override;
  void field(std::string_view name, double& value, std::string_view doc, const Limits& l) override;
  void field(std::string_view name, std::string& value, std::string_view doc,
             const Limits& l) override;
  void field(std::string_view name, std::vector<double>& value, std::string_view doc,
             const Limits& l) override;
  void field(std::string_view name, std::vector<std::string>& value, std::string_view doc,
             const Limits& l) override;
  void field(std::string_view name, std::array<double, 3>& value, std::string_view doc,
             const Limits& l) override;
};

SourceLocation location_of(const YAML::Node& node, const std::string& file);

/// Parses a YAML file (or, with `text`, a string standing for `file`); a
/// syntax error or an unreadable file becomes one diagnostic naming the place,
/// attributed to `node` (may be empty), and nullopt is returned.
std::optional<YAML::Node> parse_yaml(const std::string& file, std::vector<Diagnostic>& diagnostics,
                                     const std::string& node = "",
                                     const std::string* text = nullptr);

/// A module output's (instance, port) -> the port that produces it; nested
/// modules chain aliases, followed here to the end.
using PortRef = std::pair<std::string, std::string>;
PortRef follow_aliases(const std::map<PortRef, PortRef>& aliases, PortRef at);

/// A YAML mapping as parameter values, each with where it was written.
/// Duplicate keys (YAML keeps the last one silently) are reported to
/// `diagnostics` when given, attributed to `node`. `unknown_at_key`: unknown
/// keys are reported where the key is written (config files), else where its
/// value is (graph files).
std::map<std::string, YamlParamReader::Value> param_values(const YAML::Node& map,
                                                           const std::string& file,
                                                           std::vector<Diagnostic>* diagnostics = nullptr,
                                                           const std::string& node = "",
                                                           bool unknown_at_key = false);

/// Reads a registered node's or mode rule's Params from `reader`, reporting
/// unknown keys: a node's factory, or a mode rule, only when every value was valid.
template <class Type>
auto create_from(const Type& type, YamlParamReader& reader) {
  return type.create(reader, [&] {
    reader.finish();
    return reader.ok();
  });
}

// ---------------------------------------------------------------- declarations

struct Ref {
  std::string node;  ///< absolute id of the producer
  std::string port;
  SourceLocation where;
  std::string text;  ///< as written
  bool poisoned = false;  ///< stands for an unbound module input (already reported)
  bool absent = false;    ///< stands for an optional module input ("Type?") left unbound
};

struct ModeDecl {
  std::string name;
  std::string rule;
  std::map<std::string, YamlParamReader::Value> params;
  std::map<std::string, YamlParamReader::Value> switching;  ///< overrides of the gate's switching params
  SourceLocation where;
};

struct NodeDecl {
  std::string id;  ///< absolute, namespaced: "tabletop/cluster"
  std::string type;
  SourceLocation where;       ///< of the node entry
  SourceLocation type_where;  ///< of the `type:` value
  std::map<std::string, YamlParamReader::Value> params;
  std::vector<std::pair<std::string, Ref>> inputs;  ///< input port -> producer
  std::string branch;  ///< mode whose subgraph holds the node, "" if none
  std::vector<ModeDecl> modes;  ///< gate only
  /// `enabled: false` (or `--set ID.enabled=false`): the node is left out of
  /// the graph; where that was said.
  bool enabled = true;
  SourceLocation enabled_where;
};

/// A module input bound by the includer, checked against its declared type.
struct ModuleInputCheck {
  std::string module;  ///< instance id
  std::string input;
  std::string type;
  Ref bound;
};

struct GraphDecl {
  std::string file;
  std::string name;
  ExecutionSettings execution;
  std::vector<NodeDecl> nodes;
  std::map<std::pair<std::string, std::string>, Ref> aliases;  ///< module outputs
  std::vector<ModuleInputCheck> module_inputs;
};

/// Reads a graph file (and its subgraphs, plug-ins) into declarations.
GraphDecl read_graph(const YAML::Node& root, const std::string& file, const LoadOptions& options,
                     std::vector<Diagnostic>& diagnostics);

std::string gate_type_name();

}  // namespace graspflow::detail
