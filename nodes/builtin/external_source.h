// external_source: frames handed in by the program that runs the graph (the
// Python bindings, an application's own camera loop) through a named
// channel, in the order they are pushed.
//
//   auto ch = graspflow::sources::FrameChannel::open("cam");
//   // graph: - {id: source, type: external_source, params: {channel: cam}}
//   ch->push(depth_frame, imu_sample, stamp);   // from any thread
//   ch->close();                                // end of stream
//
// pull() waits for the next frame (the graph's admission bounds how many are
// in flight, so a producer faster than the graph is held back by push's
// `capacity`), and ends the stream once the channel is closed and drained.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <string>

#include "builtin/source_nodes.h"
#include "graspflow/node.h"
#include "messages/messages.h"

namespace graspflow::sources {

class FrameChannel {
 public:
  /// The channel of this name, made on first use; shared by every holder.
  static std::shared_ptr<FrameChannel> open(const std::string& name);
  /// Forgets the name (holders keep their channel); the next open() makes a new one.
  static void release(const std::string& name);

  /// Queues a frame; waits while `capacity` frames are queued. Throws
  /// std::logic_error once the channel is closed.
  void push(DepthFrame depth, std::optional<ImuSample> imu, double stamp);
  /// No more frames: the source ends the stream after the queued ones.
  void close();
  bool closed() const;

  struct Item {
    DepthFrame depth;
    std::optional<ImuSample> imu;
    double stamp = 0.0;
  };
  /// Waits for the next frame; nullopt when closed and drained.
  std::optional<Item> pop();

  std::size_t capacity = 8;

 private:
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<Item> items_;
  bool closed_ = false;
};

class ExternalSourceNode final : public SourceNode, public WithPorts<SourcePorts> {
 public:
  struct Params {
    std::string channel = "default";
    void visit(ParamVisitor& v);
  };
  static NodeSpec spec();
  explicit ExternalSourceNode(const Params& p);
  bool pull(Context& ctx) override;
  bool paces_itself() const override { return true; }  // frames come as the host program pushes them

 private:
  std::shared_ptr<FrameChannel> channel_;
};

}  // namespace graspflow::sources
