// Source nodes: the ToF + IMU simulator, the TUM-layout reader and the PCD
// reader. All three emit the same ports, so `graspflow run --input PATH` can
// swap one for another:
//   depth (DepthFrame)   the range image, metres, 0 = invalid, with flags
//   imu   (ImuSample)    specific force (+ gyro); absent when not known
//   truth (GroundTruth)  ground truth, when the source has it
//
// Example config:
//   - id: source
//     type: sim_source
//     params: {scene: configs/scenes/table_objects.yaml, seed: 1}
#pragma once

#include <chrono>
#include <memory>
#include <optional>

#include "graspflow/node.h"
#include "io/pcd_frame.h"
#include "messages/messages.h"
#include "sim/simulator.h"
#include "io/tum_sequence.h"

namespace graspflow::sources {

/// Ports of every depth source (sim_source, tum_source, pcd_source).
struct SourcePorts {
  Output<DepthFrame> depth{"depth", "range image (metres, 0 = invalid)"};
  Output<ImuSample> imu{"imu", "accelerometer (+gyro); absent when unknown"};
  Output<GroundTruth> truth{"truth", "ground truth, when known"};
};

/// Paces a live source: sleeps until `offset_s` after the first frame was
/// pulled, then marks the frame as arrived (Context::arrived: the wait is not
/// counted as the frame's latency or the source's time).
class Pacer {
 public:
  void wait(std::uint64_t frame, double offset_s, Context& ctx);

 private:
  std::chrono::steady_clock::time_point start_{};
};

class SimSourceNode final : public SourceNode, public WithPorts<SourcePorts> {
 public:
  struct Params {
    std::string scene = "configs/scenes/table_objects.yaml";
    std::string camera;  ///< "" = the scene's camera
    std::int64_t frames = 0;  ///< 0 = the scene's
    std::int64_t seed = 1;
    bool noise = true;
    bool realtime = false;
    std::int64_t every = 1;  ///< keep every n-th frame (same trajectory, rate / n)
    void visit(ParamVisitor& v);
  };
  static NodeSpec spec();
  explicit SimSourceNode(const Params& p);
  bool pull(Context& ctx) override;
  bool paces_itself() const override { return params_.realtime; }

 private:
  Params params_;
  std::unique_ptr<Simulator> sim_;
  std::uint64_t next_ = 0;
  Pacer pacer_;
};

class TumSourceNode final : public SourceNode, public WithPorts<SourcePorts> {
 public:
  struct Params {
    std::string path;
    int width = 640, height = 480;
    double fx = 525.0, fy = 525.0, cx = 319.5, cy = 239.5;
    double depth_scale = 5000.0;
    double min_range = 0.05, max_range = 10.0;
    double max_accel_gap = 0.05;
    bool realtime = false;
    void visit(ParamVisitor& v);
  };
  static NodeSpec spec();
  static bool accepts_input(const std::string& path) { return is_tum_folder(path); }
  explicit TumSourceNode(const Params& p);
  bool pull(Context& ctx) override;
  bool paces_itself() const override { return params_.realtime; }

 private:
  Params params_;
  TumSequence seq_;
  std::size_t next_ = 0;
  std::uint64_t imu_gaps_ = 0;
  Pacer pacer_;
};

class PcdSourceNode final : public SourceNode, public WithPorts<SourcePorts> {
 public:
  struct Params {
    std::string path;
    std::array<double, 3> gravity{0, 0, 0};  ///< unit "down" in the camera frame; 0 = unknown
    int width = 640, height = 480;
    double fx = 525.0, fy = 525.0, cx = 319.5, cy = 239.5;
    double frame_hz = 30.0;
    void visit(ParamVisitor& v);
  };
  static NodeSpec spec();
  static bool accepts_input(const std::string& path);
  explicit PcdSourceNode(const Params& p);
  bool pull(Context& ctx) override;

 private:
  Params params_;
  std::vector<std::string> files_;
  std::optional<Vec3> down_;  ///< normalised gravity, when given
  std::size_t next_ = 0;
};

}  // namespace graspflow::sources
