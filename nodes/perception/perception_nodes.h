// The paper's pipeline as nodes (thin adapters over geometry.h):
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

#include <mutex>

#include "geometry.h"
#include "graspflow/node.h"

namespace graspflow::perception {

class RangeToCloudNode final : public Node {
 public:
  static constexpr Input<DepthFrame> kDepth{"depth", "range image"};
  static constexpr Output<PointCloud> kCloud{"cloud", "organized cloud, invalid pixels NaN"};
  struct Params {
    double min_range = 0.0;
    double max_range = 1.2;
    int stride = 1;
    void visit(ParamVisitor& v);
  };
  static NodeSpec spec();
  explicit RangeToCloudNode(const Params& p) : p_(p) {}
  void process(Context& ctx) override;

 private:
  Params p_;
};

/// Gravity from the accelerometer: low-pass filtered specific force, rotated
/// into the camera frame and negated; or a fixed vector when there is no IMU.
class GravityNode final : public Node {
 public:
  static constexpr OptionalInput<ImuSample> kImu{"imu", "accelerometer sample; absent = no IMU"};
  static constexpr Output<Gravity> kGravity{"gravity", "unit down vector in the camera frame"};
  struct Params {
    double smoothing = 0.3;  ///< low-pass weight of the newest sample (1 = no filter)
    std::array<double, 3> fixed{0, 0, 0};  ///< used without IMU; [0,0,0] = unknown
    void visit(ParamVisitor& v);
  };
  static NodeSpec spec();
  explicit GravityNode(const Params& p) : p_(p) {}
  void process(Context& ctx) override;

 private:
  Params p_;
  bool have_ = false;
  Vec3 filtered_{0, 0, 0};
};

class RansacPlaneNode final : public Node {
 public:
  static constexpr Input<PointCloud> kCloud{"cloud", "organized cloud"};
  static constexpr OptionalInput<Gravity> kGravity{"gravity", "to classify the orientation"};
  static constexpr Output<PlaneEstimate> kPlane{"plane", "most prominent plane + orientation"};
  struct Params {
    double threshold = 0.012;
    int iterations = 150;
    double confidence = 0.999;
    int sample_stride = 3;
    int score_stride = 4;
    std::int64_t min_inliers = 200;
    std::int64_t seed = 1;
    double orientation_tolerance_deg = 15.0;
    bool gravity_hypotheses = false;
    void visit(ParamVisitor& v);
  };
  static NodeSpec spec();
  explicit RansacPlaneNode(const Params& p) : p_(p) {}
  void process(Context& ctx) override;

 private:
  Params p_;
};

class PlaneObjectsNode final : public Node {
 public:
  static constexpr Input<PointCloud> kCloud{"cloud", "organized cloud"};
  static constexpr Input<PlaneEstimate> kPlane{"plane", "the supporting plane"};
  static constexpr Output<Objects> kObjects{"objects", "objects on / protruding from the plane"};
  struct Params {
    std::string mode = "tabletop";
    double min_height = 0.012;
    double max_height = 0.35;
    double max_gap = 0.02;
    std::int64_t min_points = 25;
    double top_quantile = 0.95;
    double isotropy = 0.75;
    double stack_min_height = 0.019;  // 0: no stacked planes
    double stack_min_span = 0.08;
    double max_extent = 0.0;    // 0: no limit
    double max_distance = 0.0;  // 0: no limit
    int border_margin = 0;      // 0: keep objects cut by the image border
    bool outer = false;
    void visit(ParamVisitor& v);
  };
  static NodeSpec spec();
  explicit PlaneObjectsNode(const Params& p) : p_(p) {}
  void process(Context& ctx) override;

 private:
  Params p_;
};

/// The first present of up to four Objects inputs (one per mode branch).
class ObjectsMergeNode final : public Node {
 public:
  static constexpr OptionalInput<Objects> kA{"a", "objects of one branch"};
  static constexpr OptionalInput<Objects> kB{"b", "objects of another branch"};
  static constexpr OptionalInput<Objects> kC{"c", "objects of another branch"};
  static constexpr OptionalInput<Objects> kD{"d", "objects of another branch"};
  static constexpr Output<Objects> kObjects{"objects", "the branch's objects; empty when none ran"};
  using Params = NoParams;
  static NodeSpec spec();
  explicit ObjectsMergeNode(const Params&) {}
  void process(Context& ctx) override;
};

}  // namespace graspflow::perception
