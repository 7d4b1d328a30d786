#include "builtin/perception_nodes.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <spdlog/spdlog.h>

#include "graspflow/registry.h"

namespace graspflow::perception {

namespace {

/// An IMU-frame vector (accelerometer, gyroscope) in the camera frame.
Vec3 imu_to_camera(const ImuSample& s, const Vec3& v) {
  Vec3 c{};
  for (int r = 0; r < 3; ++r)
    c[r] = s.imu_to_camera[r * 3] * v[0] + s.imu_to_camera[r * 3 + 1] * v[1] +
           s.imu_to_camera[r * 3 + 2] * v[2];
  return c;
}

}  // namespace

NodeSpec RangeToCloudNode::spec() {
  return NodeSpec("range_to_cloud",
                  "Range image -> organized point cloud, dropping flagged and invalid pixels.")
      .concurrency(Concurrency::kUnlimited)
      .example(R"(- id: cloud
  type: range_to_cloud
  inputs: {depth: source/depth}
  params: {max_range: 1.0})");
}
void RangeToCloudNode::process(Context& ctx) {
  ctx.put(kPorts.cloud, cloud_from_depth(ctx.get(kPorts.depth), p_));
}
GRASPFLOW_REGISTER_NODE(RangeToCloudNode);

void GravityNode::Params::visit(ParamVisitor& v) {
  v.field("smoothing", smoothing, "low-pass weight of the newest sample (1 = raw)",
          Limits::range(0.001, 1.0));
  v.field("fixed", fixed, "gravity (down, camera frame) when there is no IMU; [0,0,0] = unknown");
  v.field("min_accel", min_accel,
          "a filtered specific force weaker than this is no gravity (free fall, a zeroed IMU; "
          "m/s^2, at rest ~9.81)",
          Limits::range(0.0, 9.0));
  v.field("restart_gap", restart_gap,
          "a gap between frames longer than this (s) restarts the filter: the old estimate is of the "
          "pose before it (independent shots, a paused stream); 0 = never. 0.5 s: a hand turns a "
          "wrist-mounted camera fully in less",
          Limits::range(0.0, 1e6));
  v.field("snap_deg", snap_deg,
          "the newest specific force this far (deg) from the filtered one on snap_frames frames in a "
          "row restarts the filter from it: a new pose that no motion explains (a reach's up to "
          "~0.5 g tilts it by at most 27 deg); 0 = never",
          Limits::range(0.0, 180.0));
  v.field("snap_frames", snap_frames, "frames in a row beyond snap_deg that restart the filter",
          Limits::range(1, 1000));
}
NodeSpec GravityNode::spec() {
  return NodeSpec("gravity",
                  "Gravity in the camera frame: low-pass filtered accelerometer rotated by "
                  "imu_to_camera (down = -specific force), or a fixed vector.")
      .concurrency(Concurrency::kSerial)
      .state("the low-pass filtered specific force and the last frame's stamp")
      .example(R"(- id: gravity
  type: gravity
  inputs: {imu: source/imu}
  params: {smoothing: 0.3})");
}
void GravityNode::process(Context& ctx) {
  Gravity g;
  if (have_ && p_.restart_gap > 0 && std::abs(ctx.stamp() - last_stamp_) > p_.restart_gap) have_ = false;
  last_stamp_ = ctx.stamp();
  if (const ImuSample* s = ctx.get_if(kPorts.imu)) {
    const Vec3 f = imu_to_camera(*s, s->accel);  // specific force in the camera frame
    if (std::isfinite(f[0]) && std::isfinite(f[1]) && std::isfinite(f[2])) {
      if (!have_) off_frames_ = 0;
      if (have_ && p_.snap_deg > 0) {
        const double dot = f[0] * filtered_[0] + f[1] * filtered_[1] + f[2] * filtered_[2];
        const double nf = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
        const double nl = std::sqrt(filtered_[0] * filtered_[0] + filtered_[1] * filtered_[1] +
                                    filtered_[2] * filtered_[2]);
        const bool off = nf > 0 && nl > 0 && dot < std::cos(p_.snap_deg * std::numbers::pi / 180) * nf * nl;
        off_frames_ = off ? off_frames_ + 1 : 0;
        if (off_frames_ >= p_.snap_frames) {
          have_ = false;  // a new pose: start from this sample
          off_frames_ = 0;
          spdlog::debug("gravity: frame {} restarts the filter (specific force {:.0f} deg off it)",
                        ctx.frame(), std::acos(std::clamp(dot / (nf * nl), -1.0, 1.0)) * 180 / std::numbers::pi);
        }
      }
      for (int k = 0; k < 3; ++k)
        filtered_[k] = have_ ? (1 - p_.smoothing) * filtered_[k] + p_.smoothing * f[k] : f[k];
      have_ = true;
    }
  }
  const double n = std::sqrt(filtered_[0] * filtered_[0] + filtered_[1] * filtered_[1] +
                             filtered_[2] * filtered_[2]);
  if (have_ && n <= p_.min_accel && !warned_) {
    spdlog::warn("gravity: the accelerometer reads {:.2f} m/s^2 (at rest ~9.81): taken as no gravity, so "
                 "plane orientation cannot be judged (an IMU that reports zeros, or free fall)",
                 n);
    warned_ = true;
  }
  if (have_ && n > p_.min_accel) {
    for (int k = 0; k < 3; ++k) g.down[k] = -filtered_[k] / n;
    g.known = true;
    g.source = "imu";
  } else {
    const auto& f = p_.fixed;
    const double m = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    if (m > 0) {
      for (int k = 0; k < 3; ++k) g.down[k] = f[k] / m;
      g.known = true;
      g.source = "parameter";
    }
  }
  ctx.put(kPorts.gravity, g);
}
GRASPFLOW_REGISTER_NODE(GravityNode);

void RansacPlaneNode::Params::visit(ParamVisitor& v) {
  RansacOptions::visit(v);
  v.field("orientation_tolerance_deg", orientation_tolerance_deg,
          "horizontal / vertical within this angle", Limits::range(0, 45));
  v.field("aim_deg", aim.aim_deg,
          "the support the hand is heading for: when most points within this angle of the optical "
          "axis lie off the largest plane, in front of it, and a parallel plane holds more of them, "
          "that nearer plane is the one (deg; 0 = the largest plane)",
          Limits::range(0, 60));
  v.field("aim_parallel_tolerance_deg", aim.parallel_tolerance_deg, "... parallel within this angle",
          Limits::range(0, 45));
  v.field("aim_min_span", aim.min_span, "... and spanning at least this across the view (m): a support",
          Limits::at_least(0));
  v.field("aim_min_separation", aim.min_separation,
          "... and at least this far in front of the largest plane (m; nearer ones, books and trays, are "
          "the analysers' stacked supports: plane_objects max_height)",
          Limits::at_least(0));
  v.field("skip_ceiling", skip_ceiling,
          "a horizontal plane the camera is below (a board's underside, a ceiling: nothing rests on it "
          "for the hand) is passed over for the most prominent plane among the other points");
}
NodeSpec RansacPlaneNode::spec() {
  return NodeSpec("ransac_plane",
                  "Most prominent plane (RANSAC, least-squares refined; inlier and outlier "
                  "counts, in-plane span, curvature) and its orientation against gravity.")
      .concurrency(Concurrency::kUnlimited)
      .example(R"(- id: plane
  type: ransac_plane
  inputs: {cloud: cloud/cloud, gravity: gravity/gravity}
  params: {threshold: 0.012, iterations: 150, seed: 1})");
}
void RansacPlaneNode::process(Context& ctx) {
  RansacOptions o = p_;
  // Seeded per frame: reproducible, and independent of thread scheduling.
  o.seed = static_cast<std::int64_t>(static_cast<std::uint64_t>(p_.seed) * 1000003ull + ctx.frame());
  const Gravity* g = ctx.get_if(kPorts.gravity);
  PlaneConstraint k;
  if (g != nullptr && g->known) k.up = -Eigen::Vector3d(g->down[0], g->down[1], g->down[2]).normalized();
  const PointCloud& cloud = ctx.get(kPorts.cloud);
  PlaneEstimate plane = aimed_plane(cloud, ransac_plane(cloud, o, k), o, p_.aim);
  if (p_.skip_ceiling && k.up) plane = below_ceiling(cloud, std::move(plane), o, *k.up, p_.orientation_tolerance_deg, k);
  classify_orientation(plane, g ? *g : Gravity{}, p_.orientation_tolerance_deg);
  ctx.put(kPorts.plane, std::move(plane));
}
GRASPFLOW_REGISTER_NODE(RansacPlaneNode);

NodeSpec PlaneObjectsNode::spec() {
  return NodeSpec("plane_objects",
                  "Objects on (or protruding from) the plane: inlier hull extruded into a prism, "
                  "grid clustering, in-plane PCA boxes, grasp points on the minor axis.")
      .concurrency(Concurrency::kUnlimited)
      .example(R"(- id: segment
  type: plane_objects
  inputs: {cloud: cloud/cloud, plane: plane/plane}
  params: {min_height: 0.012, max_gap: 0.02, min_points: 25})");
}
void PlaneObjectsNode::process(Context& ctx) {
  ctx.put(kPorts.objects, objects_on_plane(ctx.get(kPorts.cloud), ctx.get(kPorts.plane), p_));
}
GRASPFLOW_REGISTER_NODE(PlaneObjectsNode);

NodeSpec TrackObjectsNode::spec() {
  return NodeSpec("track_objects",
                  "Associates a branch's objects across frames (stable ids) and filters their "
                  "centroid and grasp points: constant-velocity Kalman filter, measurement noise "
                  "from the camera's depth noise model, the gyroscope's rotation predicted.")
      .concurrency(Concurrency::kSerial)
      .state("the tracks: filtered centroid and grasp points, velocities, last seen")
      .example(R"(- id: track
  type: track_objects
  inputs: {objects: segment/objects, cloud: cloud/cloud, imu: source/imu, plane: plane/plane}
  params: {accel_std: 0.5, match_radius: 0.05})");
}
void TrackObjectsNode::process(Context& ctx) {
  std::optional<Vec3> gyro;
  if (const ImuSample* s = ctx.get_if(kPorts.imu); s != nullptr && s->has_gyro) {
    const Vec3 w = imu_to_camera(*s, s->gyro);
    if (std::isfinite(w[0]) && std::isfinite(w[1]) && std::isfinite(w[2])) gyro = w;
  }
  const PointCloud* cloud = ctx.get_if(kPorts.cloud);
  std::optional<SupportPlane> support;
  if (const PlaneEstimate* p = ctx.get_if(kPorts.plane); p != nullptr && tracker_.options().plane_motion)
    support = support_plane(cloud, *p, tracker_.options().plane_max_curvature);
  ctx.put(kPorts.objects_out, tracker_.update(ctx.get(kPorts.objects), ctx.stamp(), gyro,
                                              cloud != nullptr ? cloud->camera.noise : DepthNoise{}, support));
}
GRASPFLOW_REGISTER_NODE(TrackObjectsNode);

}  // namespace graspflow::perception
