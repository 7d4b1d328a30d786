// The time-of-flight + IMU simulator: ray-casts a scene from a camera moving
// along its trajectory, adds the paper's noise, synthesises the accelerometer
// and gyro, and computes ground truth. Deterministic for a given seed; every
// frame can be rendered independently (frame k uses its own seeded stream).
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "io/camera_model.h"
#include "messages/messages.h"
#include "sim/scene.h"

namespace graspflow::sources {

struct CameraPose {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  ///< camera -> world (columns: x, y, z)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();      ///< world
};

/// Ideal (noise-free) render: z depth, the primitive hit and cos(incidence) per pixel.
struct IdealRender {
  int width = 0, height = 0;
  std::vector<double> depth;    ///< z in the camera frame; 0 = no hit
  std::vector<int> primitive;   ///< -1 = no hit
  std::vector<float> cos_incidence;
  /// 1 where the projector / second camera (NoiseModel::baseline along the
  /// camera's x) does not see the surface the camera sees; empty = not computed.
  std::vector<std::uint8_t> shadowed;
};

/// Camera orientation looking from `eye` at `target`, world z up; optical
/// axis = z, x right, y down. Falls back to world y as "up" when looking straight down.
Eigen::Matrix3d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target);

IdealRender render_ideal(const Scene& scene, const CameraIntrinsics& camera, const CameraPose& pose);
/// Fills ideal.shadowed: a ray from the camera's origin moved `baseline`
/// along its x axis to each surface point meets something else first.
void mark_shadows(const Scene& scene, const CameraIntrinsics& camera, const CameraPose& pose, double baseline,
                  IdealRender& ideal);
/// The geometric artefacts of NoiseModel (multipath, edge bleeding, streaks)
/// applied to an ideal depth image, seeded; the noise comes after. Nothing
/// to do (and no copies) when none of the three is on.
void add_geometric_artefacts(const NoiseModel& noise, const CameraIntrinsics& camera, std::uint64_t seed,
                             int frame, IdealRender& ideal);

struct SimFrame {
  DepthFrame depth;
  ImuSample imu;
  GroundTruth truth;
  CameraPose pose;
  double stamp = 0.0;
};

class Simulator {
 public:
  Simulator(Scene scene, CameraModel camera, std::uint64_t seed);

  /// Camera pose at time t (seconds since the start of the trajectory).
  CameraPose pose_at(double t) const;
  /// Renders frame `index` (stamp = index / rate). Deterministic per (seed, index).
  SimFrame frame(int index) const;
  int frames() const { return scene_.frames; }
  const Scene& scene() const { return scene_; }
  const CameraModel& camera() const { return camera_; }
  double duration() const { return scene_.frames / camera_.rate_hz; }

  /// Adds ToF noise and invalid-pixel flags to an ideal render (exposed for tests).
  static void add_noise(const NoiseModel& noise, const Scene& scene, const IdealRender& ideal,
                        std::uint64_t seed, int frame, DepthFrame& out);

 private:
  Eigen::Vector3d position_at(double t) const;
  ImuSample imu_at(double t, std::uint64_t frame_seed) const;
  GroundTruth truth_for(const CameraPose& pose, const IdealRender& ideal) const;

  Scene scene_;
  CameraModel camera_;
  std::uint64_t seed_;
  Eigen::Vector3d tremor_phase_;
  Eigen::Vector3d accel_bias_;
  Eigen::Vector3d gyro_bias_;
};

/// Grasp points of an object seen from a camera (docs/formats.md §3): the centres of
/// the two opposing faces along its minor axis taken parallel to the
/// supporting plane (world frame). For objects round about the support
/// normal, the axis across the camera's view is used.
std::array<Eigen::Vector3d, 2> grasp_points(const SceneObject& object,
                                            const Eigen::Vector3d& optical_axis);

}  // namespace graspflow::sources
