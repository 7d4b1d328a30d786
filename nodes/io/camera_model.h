// Depth camera models (configs/cameras/*.yaml): intrinsics, range, rate,
// time-of-flight noise and the IMU mounted on the camera.
#pragma once

#include <string>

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

  /// Std of the Gaussian depth noise at depth z (m).
  double std_at(double z) const;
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

struct CameraModel {
  std::string name = "camboard_nano";
  CameraIntrinsics intrinsics{160, 120, 80.0, 88.95, 79.5, 59.5, 0.05, 1.0};
  double rate_hz = 60.0;
  double depth_scale = 5000.0;  ///< PNG value per metre
  NoiseModel noise;
  ImuModel imu;
};

/// Loads a camera file; throws ConfigError with every problem (file:line:column).
CameraModel load_camera(const std::string& path);

}  // namespace graspflow::sources
