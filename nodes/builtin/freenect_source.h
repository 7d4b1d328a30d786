// freenect_source: a live Kinect v1 (or another camera libfreenect drives)
// with its built-in accelerometer: the paper's depth + IMU pair.
//
//   - id: source
//     type: freenect_source
//     params: {device: 0}             # or serial: "A00364A00000045A"
//
// Depth: FREENECT_DEPTH_11BIT raw codes, made metric with the calibration in
// io/fakenect_dump.h and cut to the camera file's range; intrinsics and the
// noise model from `camera` (configs/cameras/kinect_v1.yaml). Accelerometer:
// read after every depth frame (freenect_get_mks_accel), rotated by
// `imu_to_camera` (the Kinect's axes, io/fakenect_dump.h). Stamps: the
// device's clock (`clock_hz` ticks per second, unwrapped), from 0 at the
// first frame. The device is opened at the first pull, never by validate or
// dot; no device, no permission or a device that stops sending is a
// SourceGone error naming the device and what to check (exit code 1).
//
// Without hardware: libfreenect's own replay library (fakenect, Debian's
// /usr/lib/<arch>/fakenect/libfreenect.so.0.5) replays a dump from
// `graspflow record SCENE --camera configs/cameras/kinect_v1.yaml --format
// fakenect --out DIR`:
//   FAKENECT_PATH=DIR LD_LIBRARY_PATH=/usr/lib/x86_64-linux-gnu/fakenect graspflow run graphs/live.yaml
// The source checks the dump first (fakenect exits the process on a bad one).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "builtin/source_nodes.h"

struct _freenect_context;
struct _freenect_device;

namespace graspflow::sources {

class FreenectSourceNode final : public SourceNode, public WithPorts<SourcePorts> {
 public:
  struct Params {
    std::int64_t device = 0;  ///< index among the connected devices
    std::string serial;       ///< or a camera serial ("" = by index)
    std::string camera = "configs/cameras/kinect_v1.yaml";
    std::vector<double> imu_to_camera{-1, 0, 0, 0, -1, 0, 0, 0, 1};
    double clock_hz = 60e6;
    double timeout_s = 2.0;   ///< no depth frame for this long: the device is gone
    bool accelerometer = true;
    void visit(ParamVisitor& v);
  };
  static NodeSpec spec();
  explicit FreenectSourceNode(const Params& p);
  ~FreenectSourceNode() override;
  bool pull(Context& ctx) override;
  bool paces_itself() const override { return true; }  // a live camera

  /// Called by libfreenect's depth callback.
  void on_depth(const void* data, std::uint32_t timestamp);

 private:
  void open();
  void close();
  std::string device_name() const;

  Params params_;
  CameraIntrinsics camera_;
  Mat3 imu_to_camera_{};
  _freenect_context* ctx_ = nullptr;
  _freenect_device* dev_ = nullptr;
  bool replay_ = false;  ///< FAKENECT_PATH is set: a fakenect dump, not a device
  bool warned_no_accel_ = false;
  // The frame the callback delivered, not yet pulled.
  bool have_frame_ = false;
  std::vector<std::uint16_t> raw_;
  std::uint32_t timestamp_ = 0;
  // Device clock, unwrapped.
  std::optional<std::uint32_t> last_ticks_;
  std::uint64_t ticks_ = 0;
};

/// One line per device libfreenect sees (by index: fakenect cannot list
/// serials), for `graspflow devices`; throws with what to check when
/// libfreenect cannot start.
std::vector<std::string> freenect_devices();

}  // namespace graspflow::sources
