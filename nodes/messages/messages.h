// Perception message types shared by sources, filters, analysers and sinks.
// Coordinates: camera optical frame, metres, x right, y down, z forward.
#pragma once

#include <array>
#include <cmath>
#include <limits>
#include <cstdint>
#include <string>
#include <vector>

#include "graspflow/message.h"

namespace graspflow {

using Vec3 = std::array<double, 3>;
using Mat3 = std::array<double, 9>;  ///< row-major

/// A depth camera's noise: the standard deviation of one depth reading at
/// depth z, sigma(z) = sigma0 + sigma1 z + sigma2 z^2 (m). Time of flight is
/// about linear in z; structured light and active stereo about quadratic
/// (disparity noise sigma_d px over focal length f px and baseline B m gives
/// sigma2 = sigma_d / (f B)). All zero: unknown (thresholds fall back to the
/// paper's values).
struct DepthNoise {
  double sigma0 = 0.0, sigma1 = 0.0, sigma2 = 0.0;
  /// The depth image's unit (m; 1 / depth_scale): depth is rounded to it, an
  /// error uniform over one unit, of standard deviation unit / sqrt(12). A
  /// 1 mm unit (RealSense, Azure Kinect, phone) is 0.29 mm: more than a
  /// stereo camera's own noise at 20 cm (0.3 mm). 0 = depth not quantized.
  double quantum = 0.0;
  /// The depth image is averaged over (2 r + 1)^2 pixels (r in pixels; a
  /// phone's LiDAR upsampled and smoothed): sigma(z) is the averaged noise,
  /// and neighbours share all but one row or column of their windows, so
  /// their errors correlate by 2r / (2r + 1). 0 = independent pixels.
  double smoothing_px = 0.0;
  bool known() const { return sigma0 > 0 || sigma1 > 0 || sigma2 > 0; }
  /// The model's own standard deviation at depth z (without the rounding).
  double model(double z) const { return sigma0 + sigma1 * z + sigma2 * z * z; }
  /// The standard deviation at depth z: the model's, and the rounding's.
  double at(double z) const {
    const double s = model(z);
    return quantum > 0 ? std::sqrt(s * s + quantum * quantum / 12.0) : s;
  }
  /// The standard deviation of the difference of two neighbouring readings
  /// at depth z: sqrt(2 (1 - rho)) sigma for the model's part (rho the
  /// smoothing's correlation; sqrt 2 sigma without smoothing), and the
  /// rounding's, independent per pixel.
  double difference(double z) const {
    const double s = model(z);
    const double rho = smoothing_px > 0 ? 2.0 * smoothing_px / (2.0 * smoothing_px + 1.0) : 0.0;
    return std::sqrt(2.0 * (1.0 - rho) * s * s + 2.0 * quantum * quantum / 12.0);
  }
};

/// Pinhole intrinsics, the valid depth range and the depth noise of a camera.
struct CameraIntrinsics {
  int width = 640;
  int height = 480;
  double fx = 525.0, fy = 525.0, cx = 319.5, cy = 239.5;
  double min_range = 0.05;  ///< metres
  double max_range = 1.0;
  DepthNoise noise;         ///< unknown unless the camera's description gives it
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
};

/// One accelerometer (+ gyro) reading matched to a depth frame.
struct ImuSample {
  double stamp = 0.0;
  Vec3 accel{0, 0, 0};   ///< specific force in the IMU frame, m/s^2 (at rest: points up)
  Vec3 gyro{0, 0, 0};    ///< rad/s in the IMU frame
  bool has_gyro = false;
  Mat3 imu_to_camera{1, 0, 0, 0, 1, 0, 0, 0, 1};  ///< rotates IMU-frame vectors into the camera frame
};

/// Ground truth of one graspable object (docs/formats.md §3), camera frame.
struct GroundTruthObject {
  std::string name;
  Vec3 centroid{0, 0, 0};
  std::array<Vec3, 2> grasp{};
  int visible_pixels = 0;
};

/// A real thing in view that the ground truth does not grade (clutter, a
/// tray, a keypad's key): an oriented box, camera frame. A detection on it is
/// a true detection for the precision but finds nothing for the recall.
struct GroundTruthOther {
  std::string name;
  Vec3 center{0, 0, 0};
  std::array<Vec3, 3> axes{{{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};  ///< unit box axes
  Vec3 half{0, 0, 0};                                             ///< half sizes along them (m)
};

/// Ground truth of one frame (docs/formats.md §3).
struct GroundTruth {
  std::string mode = "none";
  std::vector<GroundTruthObject> objects;
  std::vector<GroundTruthOther> others;  ///< ungraded real things in view
  /// Name of the graded object the hand goes for ("" = not said).
  std::string target;
  /// Share of the support's pixels in view hidden by other things (the
  /// paper's occlusion), when the scene names its support; -1 = unknown.
  double support_hidden = -1.0;
};

/// An organized point cloud from a range image: one point per pixel, NaN
/// where the pixel is invalid; `valid` lists the valid pixel indices.
struct PointCloud {
  int width = 0, height = 0;
  std::vector<std::array<float, 3>> points;  ///< row-major; NaN = invalid
  std::vector<int> valid;                    ///< indices of finite points
  CameraIntrinsics camera;                   ///< of the (possibly decimated) grid
  /// Depth beyond which points were cut away (range_to_cloud's max_range; m).
  /// What reaches it may continue past it: a part of something, not a whole.
  float max_depth = std::numeric_limits<float>::infinity();
  /// Depth nearer than which nothing is seen: the camera's minimum range, or
  /// range_to_cloud's min_range when larger (m). What lies nearer has no
  /// point: a hole, not background.
  float min_depth = 0.0f;
  bool is_valid(int i) const { return points[i][2] == points[i][2]; }
};

/// Unit gravity ("down") in the camera frame.
struct Gravity {
  Vec3 down{0, 1, 0};
  bool known = false;   ///< false: orientation cannot be judged
  std::string source;   ///< "imu" or "parameter"
};

/// A plane's orientation against gravity. kUnknown: no gravity to judge by;
/// kNone: no plane.
enum class Orientation { kNone, kUnknown, kHorizontal, kVertical, kOblique };

/// The result-stream word (docs/formats.md §2): "horizontal", "vertical", "oblique", ...
inline const char* to_string(Orientation o) {
  switch (o) {
    case Orientation::kNone: return "none";
    case Orientation::kUnknown: return "unknown";
    case Orientation::kHorizontal: return "horizontal";
    case Orientation::kVertical: return "vertical";
    case Orientation::kOblique: return "oblique";
  }
  return "unknown";
}

/// The most prominent plane (n . p + d = 0, n unit, pointing to the camera).
struct PlaneEstimate {
  bool found = false;
  Vec3 normal{0, 0, -1};
  double d = 0.0;
  std::size_t inliers = 0, outliers = 0;   ///< over all valid points
  Orientation orientation = Orientation::kUnknown;
  double angle_to_gravity_deg = -1;        ///< between the normal and "up"; -1 unknown
  std::array<double, 2> span{0, 0};        ///< in-plane extent of the inliers (m): major, minor
  double curvature = 0.0;                  ///< largest principal curvature of the inliers (1/m)
  double band = 0.0;                       ///< the inlier distance used (m): fixed, from the noise model, or from the plane's residuals
  bool aimed = false;                      ///< a nearer plane where the hand is heading replaced the largest (ransac_plane aim_deg)
  /// Inferred, not fitted: a support seen edge-on in front of a wall, placed
  /// at the base of what stands on it (perception::find_base_support; the
  /// tabletop rule's evidence). Its inlier_mask also holds the wall's inliers,
  /// so it has no points of its own to refit.
  bool from_bases = false;
  /// The cloud held at least min_inliers valid points: a plane could have
  /// been found. False on a frame without depth (the plane modes cannot judge it).
  bool enough_points = true;
  std::vector<std::uint8_t> inlier_mask;   ///< per pixel of the cloud: 1 = on the plane
  /// outliers / inliers, the paper's prominence measure (infinite when no plane).
  double ratio() const { return inliers == 0 ? 1e30 : double(outliers) / double(inliers); }
};

/// One segmented object with its principal axes, box and grasp points.
struct DetectedObject {
  Vec3 centroid{0, 0, 0};              ///< centre of the bounding box
  std::array<Vec3, 3> axes{};          ///< unit: major, middle, minor
  Vec3 extent{0, 0, 0};                ///< full box sizes along the axes
  std::size_t points = 0;
  std::array<Vec3, 2> grasp{};         ///< the two opposing grasp points
  std::vector<int> pixels;             ///< cloud pixel indices (for drawing)
  int track = -1;                      ///< id across frames (track_objects); -1 untracked
};

/// The objects a mode's analyser found (the mode is the frame's: FrameRecord::mode).
struct Objects {
  std::vector<DetectedObject> objects;
  int target = -1;                     ///< object the hand most likely goes for, -1 none
  /// How sure (0-1) when the target comes from the hand's approach
  /// (track_objects), -1 when it is the nearest to the optical axis.
  double target_confidence = -1;
};

}  // namespace graspflow

GRASPFLOW_MESSAGE(graspflow::PointCloud, "PointCloud");
GRASPFLOW_MESSAGE(graspflow::Gravity, "Gravity");
GRASPFLOW_MESSAGE(graspflow::PlaneEstimate, "PlaneEstimate");
GRASPFLOW_MESSAGE(graspflow::Objects, "Objects");
GRASPFLOW_MESSAGE(graspflow::DepthFrame, "DepthFrame");
GRASPFLOW_MESSAGE(graspflow::ImuSample, "ImuSample");
GRASPFLOW_MESSAGE(graspflow::GroundTruth, "GroundTruth");
