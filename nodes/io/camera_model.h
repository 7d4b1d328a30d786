// Depth camera models (configs/cameras/*.yaml): intrinsics, range, rate,
// time-of-flight noise and the IMU mounted on the camera.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "graspflow/config.h"

#include "graspflow/params.h"
#include "messages/messages.h"

namespace graspflow::sources {

/// Time-of-flight noise, after the paper's measurements (Figs. 8, 9).
struct NoiseModel {
  bool enabled = true;
  double std_at_30cm = 0.005;   ///< Gaussian std of depth at 30 cm (m)
  double std_at_90cm = 0.008;   ///< ... at 90 cm; linear in between and beyond
  double wave_amplitude = 0.0015;  ///< spatially correlated "wave" error amplitude (m)
  double wave_period_px = 40.0;    ///< its spatial period in pixels
  double wave_drift = 0.2;         ///< phase change per frame (rad)
  double grazing_cos = 0.15;       ///< below this cos(incidence) the return is too weak
  double far_dropout = 0.15;       ///< probability of a low-amplitude dropout at max range
  double flying_threshold = 0.03;  ///< depth jump (m) to a neighbour that makes a flying pixel
  double flying_flagged = 0.7;     ///< fraction of flying pixels the camera flags
  double reflective_saturation = 0.25;  ///< probability a reflective surface pixel saturates
  // Other sensors' artefacts (docs/sensors.md, "Simulated sensors"); every
  // one is off by default, which is the CamBoard-class ToF camera above.
  /// sigma(z) = sigma0 + sigma1 z + sigma2 z^2 instead of the 30/90 cm line
  /// (structured light and active stereo: sigma2, from disparity noise); -1 = not given.
  double sigma0 = -1, sigma1 = -1, sigma2 = -1;
  double baseline = 0.0;           ///< projector (structured light) or second camera (stereo) offset along x (m)
  bool shadow = false;             ///< no depth where the projector / second camera cannot see the point
  double disparity_step_px = 0.0;  ///< disparity quantization (px; Kinect v1 1/8): depth comes in steps ~z^2
  int edge_bleed_px = 0;           ///< background beside a silhouette takes the foreground's depth (stereo fattening)
  double streak_rate = 0.0;        ///< probability per silhouette pixel of a streak of mixed depths ...
  int streak_length_px = 8;        ///< ... this long, running away from the object into the background
  double multipath = 0.0;          ///< ToF: extra depth at a concave corner (m), fading over ...
  int multipath_px = 6;            ///< ... this many pixels from where two surfaces meet
  int smoothing_px = 0;            ///< phone LiDAR: depth averaged over this radius, across edges too


  /// Std of the Gaussian depth noise at depth z (m).
  double std_at(double z) const;
  /// The line std_at follows (above its floor) as a DepthNoise: what perception is told.
  DepthNoise gaussian() const;
  void visit(ParamVisitor& v);  ///< the `noise:` section of a camera file
};

struct ImuModel {
  double accel_noise_std = 0.02;   ///< m/s^2 per sample
  double accel_bias_std = 0.05;    ///< per-sequence bias, m/s^2
  double gyro_noise_std = 0.002;   ///< rad/s
  double gyro_bias_std = 0.001;    ///< rad/s
  Mat3 imu_to_camera{1, 0, 0, 0, 1, 0, 0, 0, 1};
  void visit(ParamVisitor& v);  ///< the `imu:` section (imu_to_camera is a top-level key)
};

/// The `depth_noise:` section of a camera file or of a recording's
/// camera.yaml: a preset (kDepthNoisePresets), and/or the terms of
/// sigma(z) = sigma0 + sigma1 z + sigma2 z^2, and/or an active-stereo or
/// structured-light camera's baseline and disparity noise (sigma2 =
/// disparity_std_px / (fx baseline)). Given terms replace the preset's.
struct DepthNoiseFields {
  std::string preset;
  double sigma0 = -1, sigma1 = -1, sigma2 = -1;  ///< -1: not given
  double baseline = -1, disparity_std_px = -1;
  double smoothing_px = -1;  ///< -1: not given (the preset's, else 0)
  void visit(ParamVisitor& v);
};
/// Whether 9 numbers (row-major) are a rotation: orthonormal rows within 1e-3
/// and determinant +1 (an all-zero or mirrored matrix is not).
bool is_rotation(const std::vector<double>& m);
/// The error for imu_to_camera when it is not 9 numbers forming a rotation; "" when fine.
std::string imu_to_camera_problem(const std::vector<double>& m);

/// Preset names and their models (sources in docs/sensors.md).
const std::vector<std::pair<std::string, DepthNoise>>& depth_noise_presets();
/// Reads a `depth_noise:` section; problems are recorded on the section
/// (file:line:column), e.g. a baseline without disparity noise or a model
/// that gives no noise at all.
DepthNoise read_depth_noise(const ConfigSection& section, double fx);

struct CameraModel {
  std::string name = "camboard_nano";
  CameraIntrinsics intrinsics{160, 120, 80.0, 88.95, 79.5, 59.5, 0.05, 1.0, {}};
  double rate_hz = 60.0;
  double depth_scale = 5000.0;  ///< PNG value per metre
  NoiseModel noise;
  ImuModel imu;
  /// What perception is told about the noise (intrinsics.noise): the file's
  /// `depth_noise:` section, else the simulated noise's Gaussian part.
};

/// Loads a camera file; throws ConfigError with every problem (file:line:column).
CameraModel load_camera(const std::string& path);

}  // namespace graspflow::sources
