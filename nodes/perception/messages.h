// Perception message types shared by sources, filters, analysers and sinks.
// Coordinates: camera optical frame, metres, x right, y down, z forward.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "graspflow/message.h"

namespace graspflow {

using Vec3 = std::array<double, 3>;
using Mat3 = std::array<double, 9>;  ///< row-major

/// Pinhole intrinsics and the valid depth range of a depth camera.
struct CameraIntrinsics {
  int width = 640;
  int height = 480;
  double fx = 525.0, fy = 525.0, cx = 319.5, cy = 239.5;
  double min_range = 0.05;  ///< metres
  double max_range = 1.0;
};

/// Why a pixel has no depth (bit flags; 0 = valid).
enum PixelFlag : std::uint8_t {
  kPixelValid = 0,
  kPixelOutOfRange = 1,
  kPixelLowAmplitude = 2,
  kPixelSaturated = 4,
  kPixelFlying = 8,
  kPixelNoReturn = 16,  ///< the ray hit nothing
};

/// A range image: z depth per pixel (metres, 0 = invalid) and per-pixel flags.
struct DepthFrame {
  CameraIntrinsics camera;
  std::vector<float> depth;          ///< row-major, width*height; 0 = invalid
  std::vector<std::uint8_t> flags;   ///< PixelFlag bits; empty = derive from depth
  std::string origin;                ///< file or scene the frame came from

  float at(int u, int v) const { return depth[static_cast<std::size_t>(v) * camera.width + u]; }
  std::size_t valid_count() const {
    std::size_t n = 0;
    for (float d : depth) n += d > 0.0f;
    return n;
  }
};

/// One accelerometer (+ gyro) reading matched to a depth frame.
struct ImuSample {
  double stamp = 0.0;
  Vec3 accel{0, 0, 0};   ///< specific force in the IMU frame, m/s^2 (at rest: points up)
  Vec3 gyro{0, 0, 0};    ///< rad/s in the IMU frame
  bool has_gyro = false;
  Mat3 imu_to_camera{1, 0, 0, 0, 1, 0, 0, 0, 1};  ///< rotates IMU-frame vectors into the camera frame
};

/// Ground truth of one graspable object (DESIGN 4.3), camera frame.
struct GroundTruthObject {
  std::string name;
  Vec3 centroid{0, 0, 0};
  std::array<Vec3, 2> grasp{};
  int visible_pixels = 0;
};

/// Ground truth of one frame (DESIGN 4.3).
struct GroundTruth {
  std::string mode = "none";
  std::vector<GroundTruthObject> objects;
};

}  // namespace graspflow

GRASPFLOW_MESSAGE(graspflow::DepthFrame, "DepthFrame");
GRASPFLOW_MESSAGE(graspflow::ImuSample, "ImuSample");
GRASPFLOW_MESSAGE(graspflow::GroundTruth, "GroundTruth");
