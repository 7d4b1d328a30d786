// The live viewer of `graspflow run GRAPH --view [PORT]`: a Foxglove
// WebSocket server (viewer/foxglove_server.h) that serves its own page at
// http://ADDRESS:PORT/ and streams, while the graph runs:
//
//   /graspflow/overlay  foxglove.CompressedImage (PNG): the paper's Fig. 1
//                       colouring (depth grey, plane red, objects blue, boxes,
//                       grasp points), about 320 px wide
//   /graspflow/frame    graspflow.Frame: every frame's decision (mode,
//                       confidence, raw decision, outcome, objects, target,
//                       latency) and the run's counts (frames, dropped, failed, fps)
//   /graspflow/latency  graspflow.NodeLatency: each node's last time and its
//                       running mean (ms)
//
// It is fed by the run's callbacks (RunOptions::on_frame_values, on_span),
// which must stay cheap: a frame's decision is a short JSON line; the
// overlay, at most `max_fps` times a second and only while someone
// subscribes, is copied and handed to the viewer's own thread, which draws
// and encodes it (a newer frame replaces one still waiting: the latest wins).
// With nobody connected the viewer costs a few microseconds per frame.
#pragma once

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "graspflow/graph.h"
#include "graspflow/profile.h"
#include "messages/messages.h"

namespace graspflow::viewer {

class FoxgloveServer;

struct LiveViewOptions {
  std::string address = "127.0.0.1";  ///< listen here (localhost only by default)
  int port = 8765;                     ///< 0: any free port
  double max_fps = 30.0;               ///< overlay images per second at most
  int scale = 0;                       ///< overlay pixels per cloud pixel; 0: about 320 px wide
  // Where the graph's values are ("node/port"; absent ones are left out).
  std::string cloud = "cloud/cloud";
  std::string plane = "plane/plane";
  std::string objects = "gate/objects";
};

class LiveViewer {
 public:
  /// Starts the server; `node_ids` name the trace tracks (RunReport::trace_tracks).
  /// Throws std::runtime_error when it cannot listen.
  LiveViewer(const LiveViewOptions& options, const std::vector<std::string>& node_ids);
  ~LiveViewer();
  LiveViewer(const LiveViewer&) = delete;
  LiveViewer& operator=(const LiveViewer&) = delete;

  int port() const;
  std::string url() const;  ///< http://ADDRESS:PORT/
  /// RunOptions::on_frame_values: every frame, in frame order.
  void on_frame(const FrameRecord& record, const FrameValues& values);
  /// RunOptions::on_span: every node's span.
  void on_span(const TraceSpan& span);
  std::size_t clients() const;
  std::uint64_t overlays_sent() const;
  /// Blocks until a client subscribes to the frame stream (true), `stop` is
  /// set or `timeout_s` passes (false): `run --view-wait`, so that a viewer
  /// sees a recording from its first frame.
  bool wait_for_subscriber(const std::atomic<bool>& stop, double timeout_s) const;  ///< overlay messages sent (all clients)

 private:
  struct Pending {
    FrameRecord record;
    std::optional<PointCloud> cloud;
    std::optional<PlaneEstimate> plane;
    std::optional<Objects> objects;
  };
  void draw_loop();
  enum ValueRef : std::size_t { kCloudRef = 0, kPlaneRef = 1, kObjectsRef = 2 };
  /// The frame's value at options_.cloud / plane / objects, or nullptr when
  /// it did not run this frame or the graph has no such port (then never
  /// looked up again). Called from the frame thread only.
  template <class T>
  const T* value(const FrameValues& values, ValueRef which);

  LiveViewOptions options_;
  std::unique_ptr<FoxgloveServer> server_;
  std::vector<std::string> tracks_;
  // Counts of the run so far (the frame thread's).
  std::uint64_t frames_ = 0, dropped_ = 0, failed_ = 0;
  std::array<bool, 3> absent_{};  ///< per ValueRef: not a port of this graph
  double first_stamp_wall_ = -1;
  double next_overlay_wall_ = -1e9;  ///< when the next overlay is due (steady clock, s)
  // Per-node latency (on_span's thread), read when an overlay goes out.
  std::mutex latency_mutex_;
  std::vector<double> last_ms_, mean_ms_;
  std::vector<std::uint64_t> span_count_;
  // The frame waiting to be drawn, and the thread that draws it.
  std::mutex pending_mutex_;
  std::condition_variable pending_cv_;
  std::optional<Pending> pending_;
  bool stopping_ = false;
  std::thread drawer_;
};

/// The viewer's page (HTML with its script; no download at run time).
const std::string& viewer_page();

}  // namespace graspflow::viewer
