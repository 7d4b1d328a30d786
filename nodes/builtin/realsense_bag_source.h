// realsense_bag_source: a RealSense recording (.bag, as rs-record and the
// RealSense Viewer write it; io/realsense_bag.h gives the topics) with the
// D435i / D455 accelerometer and gyroscope; reader for `--input FILE.bag`
// or a folder holding one .bag.
//
//   - id: source
//     type: realsense_bag_source
//     params: {path: walk.bag}
//
// Intrinsics: the bag's camera_info. Range and noise model: a camera.yaml
// beside the bag (docs/formats.md §1; `graspflow record --format realsense`
// writes one), else the camera file `camera`, else min_range / max_range
// and no noise model. The IMU: librealsense reports motion in the depth
// camera's axes (x right, y down, z forward), so imu_to_camera defaults to
// the identity (camera.yaml's when it gives one). Stamps: the depth images'
// header stamps (the device's clock), as they are. Ground truth: a
// groundtruth.jsonl beside the bag, one line per depth frame.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "builtin/source_nodes.h"

namespace graspflow::sources {

class RealsenseBagReader;

class RealsenseBagSourceNode final : public SourceNode, public WithPorts<SourcePorts> {
 public:
  struct Params {
    std::string path;          ///< a .bag, or a folder with one
    std::string depth_topic;   ///< "" = the first /device_N/sensor_N/Depth_N/image/data
    std::string accel_topic;   ///< "" = the first .../Accel_N/imu/data
    std::string gyro_topic;    ///< "" = the first .../Gyro_N/imu/data
    bool imu = true;           ///< read the accelerometer and gyroscope
    std::string camera;        ///< camera file for range and noise, without a camera.yaml beside the bag
    double min_range = 0.1, max_range = 10.0;  ///< without either
    std::vector<double> imu_to_camera;         ///< "" = camera.yaml's, else the identity
    double max_imu_gap = 0.05;
    bool realtime = false;
    void visit(ParamVisitor& v);
  };
  static NodeSpec spec();
  static bool accepts_input(const std::string& path);
  explicit RealsenseBagSourceNode(const Params& p);
  ~RealsenseBagSourceNode() override;
  bool pull(Context& ctx) override;
  bool paces_itself() const override { return params_.realtime; }

 private:
  Params params_;
  std::string file_;
  std::unique_ptr<RealsenseBagReader> reader_;
  CameraIntrinsics camera_;
  Mat3 imu_to_camera_{1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::vector<GroundTruth> truth_;
  std::optional<double> first_stamp_;
  std::uint64_t imu_gaps_ = 0;
  Pacer pacer_;
};

/// The .bag `path` names: itself, or the one .bag in a folder (throws
/// ConfigError when there is none or several).
std::string bag_file_of(const std::string& path);

}  // namespace graspflow::sources
