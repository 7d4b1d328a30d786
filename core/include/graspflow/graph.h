// Loading, validating and running YAML graph files on a oneTBB flow graph.
//
//   graspflow::Graph graph = graspflow::Graph::load("graphs/demo.yaml", {});
//   graspflow::RunOptions options;
//   options.on_frame = [](const graspflow::FrameRecord& r) { ... };  // frame order
//   graspflow::RunReport report = graph.run(options);
//
// Graph::load throws GraphError listing every problem found.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "graspflow/diagnostics.h"
#include "graspflow/node.h"
#include "graspflow/profile.h"

namespace graspflow {

/// One `--set NODE.PARAM=VALUE` (VALUE is YAML: a scalar or a [sequence]).
/// For a gate, PARAM may be MODE.PARAM to set a mode rule's parameter.
struct Override {
  std::string node;
  std::string param;
  std::string value;
  std::string text;  ///< the original argument, for messages
  /// Parses "NODE.PARAM=VALUE"; throws std::invalid_argument naming the text.
  static Override parse(const std::string& text);
};

enum class Policy {
  kBlock,   ///< recorded data: the source waits, every frame is processed
  kLatest,  ///< live data: when the graph is full the oldest waiting frame is dropped
};

struct ExecutionSettings {
  int max_in_flight = 4;  ///< frames inside the graph at once
  Policy policy = Policy::kBlock;
  int threads = 0;  ///< worker threads; 0 = one per core
};

struct LoadOptions {
  std::vector<Override> overrides;
  /// Replaces the graph's source node (type and YAML params); used by --input.
  std::optional<std::string> source_type;
  std::string source_params_yaml;
  /// Extra sink nodes (id, type, YAML params) added to the graph; used by --output
  /// when the graph has no sink of that type.
  struct ExtraSink {
    std::string id;
    std::string type;
    std::string params_yaml;
  };
  std::vector<ExtraSink> extra_sinks;
  /// Sets one parameter on every node of a type, or adds `fallback` when the
  /// graph has no node of that type (the CLI's --output sets jsonl_sink.path).
  struct TypeOverride {
    std::string type;
    std::string param;
    std::string value_yaml;
    std::string origin;  ///< where it came from, for diagnostics ("--output")
    std::optional<ExtraSink> fallback;
    /// At most one node may take it (one output file for one sink): more is
    /// an error naming them, not lines of several sinks interleaved in one file.
    bool single = false;
  };
  std::vector<TypeOverride> type_overrides;
  /// Parameters set on the graph's source node, whatever its id or type
  /// (the CLI's --realtime: `realtime: true`). A source type without the
  /// parameter is the usual unknown-parameter error, naming `origin`.
  struct SourceParam {
    std::string param;
    std::string value_yaml;
    std::string origin;  ///< for diagnostics ("--realtime")
  };
  std::vector<SourceParam> source_params;
  /// Leave out every sink whose type writes files (NodeSpec::writes_files),
  /// except those the options above point somewhere (extra sinks, type
  /// overrides such as --output). `graspflow eval` and `bench` set it: they
  /// write only where told, never where the graph file's relative paths say.
  bool without_file_sinks = false;
};

/// Read access to every value a finished frame produced, by "node/port".
class FrameValues {
 public:
  /// The value, or nullptr when the producer did not run for this frame.
  /// Throws std::invalid_argument for an unknown port or a wrong type.
  template <Message T>
  const T* get(const std::string& ref) const {
    return static_cast<const T*>(find(ref, MessageTraits<T>::kName));
  }
  struct Impl;
  explicit FrameValues(const Impl& impl) : impl_(impl) {}

 private:
  const void* find(const std::string& ref, const char* type) const;
  const Impl& impl_;
};

struct RunOptions {
  std::optional<std::uint64_t> max_frames;  ///< stop pulling after this many frames
  std::optional<ExecutionSettings> execution;  ///< overrides the graph file's `execution:`
  std::function<void(const FrameRecord&)> on_frame;  ///< called in frame order
  /// Same, with the frame's values (for tests and tools); valid during the call.
  std::function<void(const FrameRecord&, const FrameValues&)> on_frame_values;
  const std::atomic<bool>* stop = nullptr;  ///< set it (e.g. from SIGINT) to end cleanly
  bool trace = false;  ///< keep per-node spans in RunReport::spans (trace_json)
  /// A streamed trace: every span as it is made, in frame order (from one
  /// thread at a time), none kept in the report; memory stays flat. Set, it
  /// implies `trace`. RunReport::trace_event and trace_prologue format them.
  std::function<void(const TraceSpan&)> on_span;
};

class Graph {
 public:
  /// Loads plug-ins, reads the file and its subgraphs, builds and validates.
  static Graph load(const std::string& path, const LoadOptions& options = {});
  /// Same from YAML text; relative paths resolve against `base_dir`.
  static Graph from_string(const std::string& yaml, const LoadOptions& options = {},
                           const std::string& base_dir = ".");
  /// Every problem of a graph file, without throwing; empty when valid.
  static std::vector<Diagnostic> validate(const std::string& path,
                                          const LoadOptions& options = {});

  Graph(Graph&&) noexcept;
  Graph& operator=(Graph&&) noexcept;
  ~Graph();

  /// Runs until end of stream, max_frames or stop; flushes sinks. Can be
  /// called once per Graph (sources and stateful nodes are consumed).
  RunReport run(const RunOptions& options = {});

  /// Graphviz text; mode branches are clusters.
  std::string dot() const;
  const ExecutionSettings& execution() const;
  /// Whether the graph's source paces itself (SourceNode::paces_itself, with
  /// the parameters it runs with: a live camera, a replay at its stamps).
  bool source_paces_itself() const;
  std::vector<std::string> node_ids() const;
  /// Every node's parameters as it runs with them (YAML text: the graph's or
  /// an override's value, else the default), in node order.
  struct NodeParameters {
    std::string id, type;
    std::vector<std::pair<std::string, std::string>> params;
  };
  std::vector<NodeParameters> parameters() const;
  /// Names of the gate's modes in order (empty when the graph has no gate).
  std::vector<std::string> modes() const;
  struct Impl;

 private:
  explicit Graph(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

/// The registered source type that reads `path` (a reader: a source whose
/// class declares `static bool accepts_input(const std::string&)` and takes a
/// `path` parameter), or nullopt.
std::optional<std::string> reader_for(const std::string& path);

/// Loads a plug-in shared library (registers its node types and modes).
/// Throws std::runtime_error naming the file and dlerror(). Idempotent per path.
void load_plugin(const std::string& path);
/// Forbids (false) or allows loading plug-ins for the rest of the process.
/// A graph file's `plugins:` runs code from a shared library at load, even
/// under `validate`; `graspflow --no-plugins` turns that off for graphs from
/// someone else. Then load_plugin throws, naming the path.
void set_plugins_allowed(bool allowed);

/// Documentation of every registered node type and mode rule (for `graspflow nodes`).
std::string describe_node_types(const std::string& only_type = "");

}  // namespace graspflow
