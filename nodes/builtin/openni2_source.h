// openni2_source: an OpenNI2 depth camera (PrimeSense Carmine, Asus Xtion,
// Orbbec Astra: whatever driver OpenNI2 loads from its Drivers folder) or an
// OpenNI2 recording (.oni); reader for `--input FILE.oni` (and `openni2:`,
// `openni2:URI` for a device).
//
//   - id: source
//     type: openni2_source
//     params: {path: ""}                  # the first connected device
//     params: {path: walk.oni}            # a recording, every frame in order
//
// Depth: the depth stream in PIXEL_FORMAT_DEPTH_1_MM or DEPTH_100_UM, made
// metric and cut to the camera's range. Intrinsics: the camera file or a
// camera.yaml beside the .oni when given (its size must match the stream),
// else from the stream's fields of view (fx = w / 2 / tan(hfov / 2), centre
// (w - 1) / 2); noise model and range from the same file. Stamps: the
// frames' device timestamps (microseconds; OpenNI2's Recorder writes the
// first frame of an .oni at 0). OpenNI2 carries no IMU, so
// gravity comes from an accelerometer file in the TUM layout (stamps in the
// device clock's seconds; `accelerometer`, or accelerometer.txt beside the
// .oni) or from a fixed reading (`accel`, a camera held still). A live
// device is opened at the first pull, never by validate or dot; no device,
// no permission or a device that stops sending is a SourceGone error naming
// the device and what to check (exit code 1). A recording plays every
// frame, in order, as fast as the graph takes them (OpenNI2's manual
// playback; `realtime: true`: at the recorded rate).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "builtin/source_nodes.h"
#include "io/tum_sequence.h"

namespace graspflow::sources {

struct Openni2Session;

class Openni2SourceNode final : public SourceNode, public WithPorts<SourcePorts> {
 public:
  struct Params {
    std::string path;           ///< "" = the first device; a device URI; or an .oni file
    std::string camera;         ///< camera file: intrinsics, range, noise ("" = from the stream)
    double min_range = 0.3, max_range = 5.0;  ///< without a camera file or camera.yaml
    std::string accelerometer;  ///< TUM accelerometer.txt ("" = the one beside the .oni, if any)
    std::vector<double> accel;  ///< or a fixed reading [ax, ay, az] (m/s^2, camera axes)
    std::vector<double> imu_to_camera;  ///< [] = camera.yaml's, else the identity
    double max_imu_gap = 0.05;
    double timeout_s = 2.0;     ///< no depth frame for this long: the device is gone
    bool realtime = false;      ///< a recording at its recorded rate instead of every frame
    void visit(ParamVisitor& v);
  };
  static NodeSpec spec();
  static bool accepts_input(const std::string& path);
  explicit Openni2SourceNode(const Params& p);
  ~Openni2SourceNode() override;
  bool pull(Context& ctx) override;
  /// A device always; a recording when played at its recorded rate.
  bool paces_itself() const override { return !recording_ || params_.realtime; }

 private:
  void open();
  std::string device_name() const;

  Params params_;
  bool recording_ = false;    ///< path is an .oni file
  std::string file_;          ///< the .oni, resolved
  std::optional<CameraIntrinsics> given_camera_;  ///< from the camera file or camera.yaml
  CameraIntrinsics camera_;
  Mat3 imu_to_camera_{1, 0, 0, 0, 1, 0, 0, 0, 1};
  TumSequence accel_;         ///< accelerometer samples (accel_.accel), when any
  std::optional<Vec3> fixed_accel_;
  std::vector<GroundTruth> truth_;
  std::unique_ptr<Openni2Session> session_;
  int frames_total_ = 0;      ///< a recording's frame count (0 = live)
  int frames_read_ = 0;
  std::uint64_t imu_gaps_ = 0;
};

/// One line per device OpenNI2 sees, for `graspflow devices`; throws with
/// what to check when OpenNI2 cannot start.
std::vector<std::string> openni2_devices();

}  // namespace graspflow::sources
