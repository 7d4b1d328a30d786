// Admission: how many frames are inside the graph at once, and what happens
// to a new frame when it is full.
//
//   block  (offline data): the source waits; every frame is processed
//          (a limiter_node between the input node and the graph's entry).
//   latest (live): at most one frame waits; a newer one replaces it and the
//          older is dropped with a reason (counted, never lost silently).
//
// Frames reach the entry in whatever order the threads that let them in run;
// each admitted frame carries its admission number (FrameState::admitted), and
// the executor's sequencer in front of every serial node outside the mode
// branches puts frames back in that order.
#pragma once

#include <oneapi/tbb/flow_graph.h>

#include <functional>
#include <memory>
#include <mutex>

#include "graspflow/graph.h"
#include "internal.h"

namespace graspflow::detail {

using Token = std::shared_ptr<FrameState>;

class Admission {
 public:
  /// Connects `input` to `entry` under the policy of `exec`; `dropped` is
  /// called for a frame that gave way (it is marked dropped first).
  Admission(oneapi::tbb::flow::graph& graph, const ExecutionSettings& exec,
            oneapi::tbb::flow::input_node<Token>& input, oneapi::tbb::flow::receiver<Token>& entry,
            std::function<void(const Token&)> dropped);
  /// A frame left the graph: let the next one in.
  void release();

 private:
  void admit(const Token& t);

  ExecutionSettings exec_;
  oneapi::tbb::flow::receiver<Token>& entry_;
  std::function<void(const Token&)> dropped_;
  std::unique_ptr<oneapi::tbb::flow::limiter_node<Token>> limiter_;
  std::unique_ptr<oneapi::tbb::flow::function_node<Token, oneapi::tbb::flow::continue_msg>> admit_;
  std::mutex mutex_;
  int in_flight_ = 0;
  std::uint64_t next_admitted_ = 0;  ///< latest: the next admission number
  Token held_;
};

}  // namespace graspflow::detail
