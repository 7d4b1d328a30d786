// Depth sequences on disk in the TUM RGB-D layout (docs/formats.md §1): reading,
// writing, accelerometer matching and ground truth (docs/formats.md §3).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "io/camera_model.h"
#include "messages/messages.h"

namespace graspflow::sources {

struct TumDepthEntry {
  double stamp = 0.0;
  std::string png;  ///< path relative to the sequence folder
  int line = 0;     ///< line in depth.txt
};

/// A timestamped IMU vector: an accelerometer.txt or gyroscope.txt line.
struct TumImuEntry {
  double stamp = 0.0;
  Vec3 value{0, 0, 0};  ///< specific force (m/s^2) or angular velocity (rad/s), IMU frame
};

struct TumSequence {
  std::string dir;
  CameraIntrinsics camera;
  double depth_scale = 5000.0;
  Mat3 imu_to_camera{1, 0, 0, 0, 1, 0, 0, 0, 1};
  bool has_camera_file = false;
  std::vector<TumDepthEntry> depth;
  std::vector<TumImuEntry> accel;  ///< empty: no accelerometer.txt
  std::vector<TumImuEntry> gyro;   ///< angular velocity (rad/s, IMU frame); empty: no gyroscope.txt
  std::vector<GroundTruth> truth;    ///< per depth frame; empty: no groundtruth.jsonl
};

/// A sequence's camera.yaml (docs/formats.md §1): intrinsics, range, depth
/// scale, frame rate, IMU axes, noise model. width, height, fx and fy are
/// required; the rest default to `fallback`. Throws ConfigError naming the
/// file, line and key.
struct SequenceCameraFile {
  CameraIntrinsics camera;
  double depth_scale = 5000.0;
  double rate_hz = 30.0;
  std::optional<Mat3> imu_to_camera;  ///< when the file gives one
};
SequenceCameraFile read_sequence_camera(const std::string& path, const CameraIntrinsics& fallback,
                                        double fallback_depth_scale);

/// Reads an accelerometer.txt ("timestamp ax ay az" per line, increasing,
/// finite; # comments). Throws ConfigError naming the file and line.
std::vector<TumImuEntry> read_tum_accel(const std::string& path);
/// The same for a gyroscope.txt ("timestamp wx wy wz", rad/s).
std::vector<TumImuEntry> read_tum_gyro(const std::string& path);

/// Opens a sequence folder: parses depth.txt, accelerometer.txt, camera.yaml
/// and groundtruth.jsonl, checking order, duplicates and values. Throws
/// ConfigError naming the file and line. `fallback` gives the intrinsics
/// when there is no camera.yaml.
TumSequence open_tum(const std::string& dir, const CameraIntrinsics& fallback,
                     double fallback_depth_scale);

/// Reads depth frame i (metres; 0 = invalid). Throws std::runtime_error naming
/// the PNG when it is missing, unreadable, of the wrong format or size.
DepthFrame read_tum_depth(const TumSequence& seq, std::size_t i);

/// The accelerometer sample nearest to `stamp`, or nullopt when there is none
/// within `max_gap` seconds; with the gyroscope sample nearest to it when
/// one is within `max_gap` too (has_gyro).
std::optional<ImuSample> tum_imu_at(const TumSequence& seq, double stamp, double max_gap);

/// Ground truth as one JSON line (docs/formats.md §3) and back.
std::string format_truth_line(std::uint64_t frame, double stamp, const GroundTruth& truth);
GroundTruth parse_truth_line(const std::string& line, const std::string& where);
/// Every line of a groundtruth.jsonl (blank lines skipped), each parsed with
/// its file:line for errors; the caller checks the count against its frames.
std::vector<GroundTruth> read_truth_lines(const std::string& path);

/// Writes one frame into an open sequence folder (depth/NNNNNN.png) and
/// returns its depth.txt line. Depth is quantised to 1/depth_scale metres.
std::string write_tum_depth(const std::string& dir, std::uint64_t index, double stamp,
                            const DepthFrame& frame, double depth_scale);

/// camera.yaml text for a sequence.
std::string format_tum_camera(const CameraIntrinsics& camera, double depth_scale,
                              const Mat3& imu_to_camera, double rate_hz);

/// Is `path` a folder in the TUM layout (has depth.txt)?
bool is_tum_folder(const std::string& path);

}  // namespace graspflow::sources
