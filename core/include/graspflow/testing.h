// Test helpers for node authors: run one node without a graph.
//
//   graspflow::testing::NodeHarness dut("scale", "{factor: 3}");
//   dut.set("in", graspflow::Scalar{2.0});
//   dut.run();
//   EXPECT_DOUBLE_EQ(dut.output<graspflow::Scalar>("out")->value, 6.0);
#pragma once

#include <memory>
#include <string>

#include "graspflow/diagnostics.h"
#include "graspflow/node.h"

namespace graspflow::testing {

class NodeHarness {
 public:
  /// Builds a registered node type from inline YAML parameters; throws
  /// GraphError (with the parameter errors) when they are invalid.
  explicit NodeHarness(const std::string& type, const std::string& params_yaml = "{}");
  ~NodeHarness();

  template <Message T>
  NodeHarness& set(const std::string& input, T value) {
    set_raw(input, MessageTraits<T>::kName, std::make_shared<const T>(std::move(value)));
    return *this;
  }
  NodeHarness& set_frame(std::uint64_t frame, double stamp = 0.0);
  /// Runs `process` once (exceptions propagate). For a source: `pull`, returning its result.
  bool run();
  /// Runs a sink's `consume` with this record (its `start` first, once).
  void consume(const FrameRecord& record);
  void close();
  template <Message T>
  const T* output(const std::string& port) const {
    return static_cast<const T*>(output_raw(port, MessageTraits<T>::kName));
  }
  /// Empties inputs and outputs.
  void clear();
  const NodeSpec& spec() const;

 private:
  void set_raw(const std::string& input, const char* type, std::shared_ptr<const void> value);
  const void* output_raw(const std::string& port, const char* type) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace graspflow::testing
