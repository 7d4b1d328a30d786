// The node contract: typed ports, a parameter struct and a concurrency,
// declared in one place beside the class and registered with one macro.
//
//   struct ScalePorts {                       // the ports: one member each
//     graspflow::Input<graspflow::Scalar> in{"in", "value to scale"};
//     graspflow::Output<graspflow::Scalar> out{"out", "scaled value"};
//   };
//   class ScaleNode final : public graspflow::Node, public graspflow::WithPorts<ScalePorts> {
//    public:
//     struct Params { double factor = 2.0; void visit(graspflow::ParamVisitor& v) {...} };
//     static graspflow::NodeSpec spec() {
//       return graspflow::NodeSpec("scale", "Multiplies a scalar.")
//           .concurrency(graspflow::Concurrency::kUnlimited);
//     }
//     explicit ScaleNode(const Params& p) : params_(p) {}
//     void process(graspflow::Context& ctx) override {
//       ctx.put(kPorts.out, graspflow::Scalar{ctx.get(kPorts.in).value * params_.factor});
//     }
//    private:
//     Params params_;
//   };
//   GRASPFLOW_REGISTER_NODE(ScaleNode);
//
// The port list is the Ports struct's members (the registry enumerates them),
// so there is no second list to forget. Bodies use the typed handles, never
// strings.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "graspflow/message.h"
#include "graspflow/params.h"
#include "graspflow/ports.h"

namespace graspflow {

/// serial: the node keeps state, one frame at a time, in frame order of
/// arrival. unlimited: the node is pure, frames run in parallel.
enum class Concurrency { kSerial, kUnlimited };

/// How the framework drives a node.
enum class NodeKind {
  kProcess,  ///< runs once per frame when its inputs are ready
  kSource,   ///< produces frames; exactly one per graph
  kSink,     ///< sees every frame (any outcome) in frame order, after the frame finished
  kGate,     ///< the mode gate (built in)
};

/// Everything the framework knows of a node type besides its factory.
class NodeSpec {
 public:
  NodeSpec(std::string type, std::string doc) : type_(std::move(type)), doc_(std::move(doc)) {}

  NodeSpec& concurrency(Concurrency c) {
    concurrency_ = c;
    return *this;
  }
  /// What the node remembers from frame to frame (a filter's estimate, a read
  /// position, an open file). A node with state must be serial; each run of
  /// a graph builds its nodes afresh, so the state belongs to the run.
  NodeSpec& state(std::string doc) {
    state_ = std::move(doc);
    return *this;
  }
  /// The node writes files named by its parameters (a results file, images).
  /// Commands that run a graph for their own figures (eval, bench) leave such
  /// sinks out unless told where to write (LoadOptions::without_file_sinks).
  NodeSpec& writes_files() {
    writes_files_ = true;
    return *this;
  }
  /// A YAML usage snippet (a `nodes:` entry); tests load it so it stays true.
  NodeSpec& example(std::string yaml) {
    example_ = std::move(yaml);
    return *this;
  }
  // Used by the framework: the registry adds the ports of a node's Ports
  // struct; the gate's ports are made from its modes.
  NodeSpec& kind(NodeKind k) {
    kind_ = k;
    return *this;
  }
  NodeSpec& add_input(PortSpec p) {
    inputs_.push_back(std::move(p));
    return *this;
  }
  NodeSpec& add_output(PortSpec p) {
    outputs_.push_back(std::move(p));
    return *this;
  }

  const std::string& type() const { return type_; }
  const std::string& doc() const { return doc_; }
  const std::string& example_yaml() const { return example_; }
  const std::string& state_doc() const { return state_; }
  const std::vector<PortSpec>& inputs() const { return inputs_; }
  const std::vector<PortSpec>& outputs() const { return outputs_; }
  Concurrency concurrency() const { return concurrency_; }
  NodeKind kind() const { return kind_; }
  bool file_writer() const { return writes_files_; }

 private:
  std::string type_;
  std::string doc_;
  std::string example_;
  std::string state_;
  std::vector<PortSpec> inputs_;
  std::vector<PortSpec> outputs_;
  Concurrency concurrency_ = Concurrency::kSerial;
  NodeKind kind_ = NodeKind::kProcess;
  bool writes_files_ = false;
};


namespace detail {
struct FrameState;
struct PortBinding;
}  // namespace detail

/// Error a node body throws to fail the current frame with a message.
class NodeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Error a source throws when it cannot go on at all (no camera connected,
/// no permission to open it, the device unplugged): the run stops at once,
/// as when a source gives up (exit code 1), instead of failing frame after
/// frame. The message should name the device and what to check.
class SourceGone : public NodeError {
 public:
  using NodeError::NodeError;
};

/// A node's view of the current frame: typed reads of its inputs, typed
/// writes of its outputs. Valid only during the call it is passed to.
class Context {
 public:
  Context(detail::FrameState& frame, const detail::PortBinding& binding)
      : frame_(frame), binding_(binding) {}

  std::uint64_t frame() const;
  double stamp() const;
  /// Sources set the frame's timestamp (seconds).
  void set_stamp(double seconds);
  /// A source that paces itself (a recording replayed at its timestamps)
  /// calls this once it has waited for the frame's time: the frame's latency
  /// and the source's own time count from now, not from the start of the
  /// wait (which is the camera's frame period, not work).
  void arrived();

  template <Message T>
  const T& get(const Input<T>& port) const {
    const void* p = read(port.name);
    if (p == nullptr) throw NodeError(std::string("required input '") + port.name + "' is empty");
    return *static_cast<const T*>(p);
  }
  template <Message T>
  const T* get_if(const OptionalInput<T>& port) const {
    return static_cast<const T*>(read(port.name));
  }
  template <Message T>
  const T* get_if(const Input<T>& port) const {
    return static_cast<const T*>(read(port.name));
  }
  /// Shares an input without copying it (to pass it on, or keep it).
  template <Message T>
  std::shared_ptr<const T> share(const Input<T>& port) const {
    return std::static_pointer_cast<const T>(read_shared(port.name));
  }
  template <Message T>
  std::shared_ptr<const T> share_optional(const OptionalInput<T>& port) const {
    return std::static_pointer_cast<const T>(read_shared(port.name));
  }
  /// What this call put on an output (nullptr: nothing yet): a mode rule
  /// reads its own evidence back in ModeRule::clearance.
  template <Message T>
  const T* written(const Output<T>& port) const {
    return static_cast<const T*>(read_output(port.name));
  }
  template <Message T>
  void put(const Output<T>& port, T value) {
    write(port.name, std::make_shared<const T>(std::move(value)));
  }
  template <Message T>
  void put(const Output<T>& port, std::shared_ptr<const T> value) {
    write(port.name, std::move(value));
  }

 private:
  const void* read(const char* key) const;
  std::shared_ptr<const void> read_shared(const char* key) const;
  const void* read_output(const char* key) const;
  void write(const char* key, std::shared_ptr<const void> value);

  detail::FrameState& frame_;
  const detail::PortBinding& binding_;
};

/// Base of process nodes. `process` is called once per frame whose inputs
/// are ready; throwing fails that frame (the graph goes on).
class Node {
 public:
  virtual ~Node() = default;
  virtual void process(Context& ctx) = 0;
};

/// Base of source nodes. `pull` fills the outputs of the next frame and
/// returns false at end of stream. Called serially.
class SourceNode : public Node {
 public:
  virtual bool pull(Context& ctx) = 0;
  /// Whether frames come at the world's pace, not as fast as the graph takes
  /// them: a live camera, a subscription, a recording replayed at its
  /// timestamps. With `policy: latest` a source that does not is read as
  /// fast as it can be, and the CLI says so.
  virtual bool paces_itself() const { return false; }
  void process(Context& ctx) final { pull(ctx); }
};

enum class Outcome { kProcessed, kGated, kDropped, kFailed };
const char* to_string(Outcome outcome);

/// What the framework knows of a finished frame; sinks and callbacks get it.
struct FrameRecord {
  std::uint64_t frame = 0;
  double stamp = 0.0;
  Outcome outcome = Outcome::kProcessed;
  std::string mode = "none";   ///< the gate's decision, "none" when gated or no gate
  double confidence = 0.0;     ///< the gate's confidence in `mode` (0 when held without its rule)
  /// The decision on this frame alone, before the gate's switching policy
  /// (README, "Switching"); equal to mode and confidence without a policy.
  std::string raw_mode = "none";
  double raw_confidence = 0.0;
  std::string failed_node;     ///< node id, when outcome is failed
  std::string error;           ///< failure message or drop reason
  double latency_ms = 0.0;     ///< from the source's pull to the end of the last node
};

/// Base of sink nodes: `consume` is called for every frame in frame order,
/// whatever its outcome; inputs are empty when their producer did not run.
/// `close` is called once at the end of the stream (flush files there).
class SinkNode : public Node {
 public:
  /// Called once when the run starts, before the first frame is pulled.
  virtual void start() {}
  virtual void consume(const FrameRecord& record, Context& ctx) = 0;
  virtual void close() {}
  void process(Context&) final {}
};

}  // namespace graspflow
