// The paper's pipeline as nodes (thin adapters over geometry.h; each node's
// parameters are its algorithm's options struct):
//
//   - id: cloud
//     type: range_to_cloud
//     inputs: {depth: source/depth}          # DepthFrame -> PointCloud
//   - id: gravity
//     type: gravity
//     inputs: {imu: source/imu}              # ImuSample (optional) -> Gravity
//   - id: plane
//     type: ransac_plane
//     inputs: {cloud: cloud/cloud, gravity: gravity/gravity}   # -> PlaneEstimate
//   - id: objects
//     type: plane_objects
//     inputs: {cloud: cloud/cloud, plane: plane/plane}         # -> Objects
#pragma once

#include "perception/perception.h"
#include "perception/tracking.h"
#include "graspflow/node.h"

namespace graspflow::perception {

/// Ports of RangeToCloudNode.
struct RangeToCloudPorts {
  Input<DepthFrame> depth{"depth", "range image"};
  Output<PointCloud> cloud{"cloud", "organized cloud, invalid pixels NaN"};
};
class RangeToCloudNode final : public Node, public WithPorts<RangeToCloudPorts> {
 public:
  using Params = CloudOptions;
  static NodeSpec spec();
  explicit RangeToCloudNode(const Params& p) : p_(p) {}
  void process(Context& ctx) override;

 private:
  Params p_;
};

/// Ports of GravityNode.
struct GravityPorts {
  OptionalInput<ImuSample> imu{"imu", "accelerometer sample; absent = no IMU"};
  Output<Gravity> gravity{"gravity", "unit down vector in the camera frame"};
};
/// Gravity from the accelerometer: low-pass filtered specific force, rotated
/// into the camera frame and negated; or a fixed vector when there is no IMU.
class GravityNode final : public Node, public WithPorts<GravityPorts> {
 public:
  struct Params {
    double smoothing = 0.3;  ///< low-pass weight of the newest sample (1 = no filter)
    std::array<double, 3> fixed{0, 0, 0};  ///< used without IMU; [0,0,0] = unknown
    /// A filtered specific force weaker than this (m/s^2) is no gravity: an IMU
    /// in free fall, or one that reports zeros. At rest it reads ~9.81.
    double min_accel = 1.0;
    /// A gap between frames longer than this (s) restarts the filter: the
    /// filtered force describes the pose before the gap, not after it
    /// (independent shots, a paused recording, a stalled stream). 0 = never.
    double restart_gap = 0.5;
    /// The newest specific force this far (deg) from the filtered one on
    /// `snap_frames` frames in a row restarts the filter from it: a pose
    /// change no motion explains (0 = never). A hand's reach accelerates at up
    /// to about half a g, which tilts the specific force by atan(0.5) = 27 deg.
    double snap_deg = 30.0;
    std::int64_t snap_frames = 1;
    void visit(ParamVisitor& v);
  };
  static NodeSpec spec();
  explicit GravityNode(const Params& p) : p_(p) {}
  void process(Context& ctx) override;

 private:
  Params p_;
  bool have_ = false;
  Vec3 filtered_{0, 0, 0};
  double last_stamp_ = 0;
  std::int64_t off_frames_ = 0;  ///< frames in a row beyond snap_deg
  bool warned_ = false;  ///< about an accelerometer that reads no gravity
};

/// Ports of RansacPlaneNode.
struct RansacPlanePorts {
  Input<PointCloud> cloud{"cloud", "organized cloud"};
  OptionalInput<Gravity> gravity{"gravity", "to classify the orientation"};
  Output<PlaneEstimate> plane{"plane", "most prominent plane + orientation"};
};
class RansacPlaneNode final : public Node, public WithPorts<RansacPlanePorts> {
 public:
  struct Params : RansacOptions {
    double orientation_tolerance_deg = 15.0;  ///< horizontal / vertical within this angle
    AimOptions aim;                           ///< the support the hand is heading for (aimed_plane)
    bool skip_ceiling = false;                ///< a horizontal plane the camera is below is passed over (below_ceiling)
    void visit(ParamVisitor& v);
  };
  static NodeSpec spec();
  explicit RansacPlaneNode(const Params& p) : p_(p) {}
  void process(Context& ctx) override;

 private:
  Params p_;
};

/// Ports of PlaneObjectsNode.
struct PlaneObjectsPorts {
  Input<PointCloud> cloud{"cloud", "organized cloud"};
  Input<PlaneEstimate> plane{"plane", "the supporting plane"};
  Output<Objects> objects{"objects", "objects on / protruding from the plane"};
};
class PlaneObjectsNode final : public Node, public WithPorts<PlaneObjectsPorts> {
 public:
  using Params = PlaneObjectsOptions;
  static NodeSpec spec();
  explicit PlaneObjectsNode(const Params& p) : p_(p) {}
  void process(Context& ctx) override;

 private:
  Params p_;
};

/// Ports of TrackObjectsNode.
struct TrackObjectsPorts {
  Input<Objects> objects{"objects", "this frame's detections"};
  OptionalInput<PointCloud> cloud{"cloud", "the frame's cloud: its camera's depth noise model"};
  OptionalInput<ImuSample> imu{"imu", "the gyroscope: the camera's rotation between frames"};
  OptionalInput<PlaneEstimate> plane{"plane", "the support the objects are fixed to: the camera's motion along its normal"};
  Output<Objects> objects_out{"objects", "the detections with track ids and filtered centroid and grasp points"};
};
/// Object tracking across frames (perception/tracking.h).
class TrackObjectsNode final : public Node, public WithPorts<TrackObjectsPorts> {
 public:
  using Params = TrackerOptions;
  static NodeSpec spec();
  explicit TrackObjectsNode(const Params& p) : tracker_(p) {}
  void process(Context& ctx) override;

 private:
  ObjectTracker tracker_;
};

}  // namespace graspflow::perception
