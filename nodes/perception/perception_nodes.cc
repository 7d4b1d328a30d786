#include "perception_nodes.h"

#include <cmath>

#include "graspflow/registry.h"

namespace graspflow::perception {

void RangeToCloudNode::Params::visit(ParamVisitor& v) {
  v.field("min_range", min_range, "drop points nearer than this (m)", Limits::at_least(0));
  v.field("max_range", max_range, "drop points farther than this (m)", Limits::at_least(0));
  v.field("stride", stride, "keep every n-th pixel in u and v (decimation)", Limits::range(1, 16));
}
NodeSpec RangeToCloudNode::spec() {
  return NodeSpec("range_to_cloud",
                  "Range image -> organized point cloud, dropping flagged and invalid pixels.")
      .input(kDepth)
      .output(kCloud)
      .concurrency(Concurrency::kUnlimited)
      .example(R"(- id: cloud
  type: range_to_cloud
  inputs: {depth: source/depth}
  params: {max_range: 1.0})");
}
void RangeToCloudNode::process(Context& ctx) {
  ctx.put(kCloud, cloud_from_depth(ctx.get(kDepth), {p_.min_range, p_.max_range, p_.stride}));
}
GRASPFLOW_REGISTER_NODE(RangeToCloudNode);

void GravityNode::Params::visit(ParamVisitor& v) {
  v.field("smoothing", smoothing, "low-pass weight of the newest sample (1 = raw)",
          Limits::range(0.001, 1.0));
  v.field("fixed", fixed, "gravity (down, camera frame) when there is no IMU; [0,0,0] = unknown");
}
NodeSpec GravityNode::spec() {
  return NodeSpec("gravity",
                  "Gravity in the camera frame: low-pass filtered accelerometer rotated by "
                  "imu_to_camera (down = -specific force), or a fixed vector.")
      .input(kImu)
      .output(kGravity)
      .concurrency(Concurrency::kSerial);
}
void GravityNode::process(Context& ctx) {
  Gravity g;
  if (const ImuSample* s = ctx.get_if(kImu)) {
    Vec3 f{};  // specific force in the camera frame
    for (int r = 0; r < 3; ++r)
      f[r] = s->imu_to_camera[r * 3] * s->accel[0] + s->imu_to_camera[r * 3 + 1] * s->accel[1] +
             s->imu_to_camera[r * 3 + 2] * s->accel[2];
    if (std::isfinite(f[0]) && std::isfinite(f[1]) && std::isfinite(f[2])) {
      for (int k = 0; k < 3; ++k)
        filtered_[k] = have_ ? (1 - p_.smoothing) * filtered_[k] + p_.smoothing * f[k] : f[k];
      have_ = true;
    }
  }
  const double n = std::sqrt(filtered_[0] * filtered_[0] + filtered_[1] * filtered_[1] +
                             filtered_[2] * filtered_[2]);
  if (have_ && n > 1.0) {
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
  ctx.put(kGravity, g);
}
GRASPFLOW_REGISTER_NODE(GravityNode);

void RansacPlaneNode::Params::visit(ParamVisitor& v) {
  v.field("threshold", threshold, "inlier distance to the plane (m)", Limits::range(1e-4, 0.5));
  v.field("iterations", iterations, "at most this many hypotheses", Limits::range(1, 100000));
  v.field("confidence", confidence, "adaptive stop: probability of having drawn an all-inlier sample",
          Limits::range(0.0, 1.0));
  v.field("sample_stride", sample_stride, "hypotheses from every n-th valid point",
          Limits::range(1, 64));
  v.field("score_stride", score_stride, "score on every n-th valid point", Limits::range(1, 64));
  v.field("min_inliers", min_inliers, "fewer inliers: no plane", Limits::at_least(3));
  v.field("seed", seed, "random seed");
  v.field("orientation_tolerance_deg", orientation_tolerance_deg,
          "horizontal / vertical within this angle", Limits::range(0, 45));
  v.field("gravity_hypotheses", gravity_hypotheses,
          "with gravity known, a third of the hypotheses horizontal (1 point) and a third vertical "
          "(2 points); off by default (measured: occlusion 80 % 96.7 -> 100 % tabletop, but the pot "
          "approach 96.7 -> 91.7 %: the counter wins more often)");
}
NodeSpec RansacPlaneNode::spec() {
  return NodeSpec("ransac_plane",
                  "Most prominent plane (RANSAC, least-squares refined; inlier and outlier "
                  "counts) and its orientation against gravity.")
      .input(kCloud)
      .input(kGravity)
      .output(kPlane)
      .concurrency(Concurrency::kUnlimited);
}
void RansacPlaneNode::process(Context& ctx) {
  RansacOptions o;
  o.threshold = p_.threshold;
  o.iterations = p_.iterations;
  o.confidence = p_.confidence;
  o.sample_stride = p_.sample_stride;
  o.score_stride = p_.score_stride;
  o.min_inliers = static_cast<std::size_t>(p_.min_inliers);
  // Seeded per frame: reproducible, and independent of thread scheduling.
  o.seed = static_cast<std::uint64_t>(p_.seed) * 1000003ull + ctx.frame();
  const Gravity* g = ctx.get_if(kGravity);
  if (p_.gravity_hypotheses && g != nullptr && g->known)
    o.up = -Eigen::Vector3d(g->down[0], g->down[1], g->down[2]).normalized();
  PlaneEstimate plane = ransac_plane(ctx.get(kCloud), o);
  classify_orientation(plane, g ? *g : Gravity{}, p_.orientation_tolerance_deg);
  ctx.put(kPlane, std::move(plane));
}
GRASPFLOW_REGISTER_NODE(RansacPlaneNode);

void PlaneObjectsNode::Params::visit(ParamVisitor& v) {
  v.field("mode", mode, "name written in the Objects message");
  v.field("min_height", min_height, "points nearer the plane are plane noise (m)", Limits::at_least(0));
  v.field("max_height", max_height, "ignore points farther above the plane (m)", Limits::at_least(0));
  v.field("max_gap", max_gap, "grid neighbours farther apart belong to different objects (m)",
          Limits::at_least(1e-4));
  v.field("min_points", min_points, "smaller clusters are dropped", Limits::at_least(1));
  v.field("top_quantile", top_quantile, "height quantile taken as the object's top",
          Limits::range(0.5, 1.0));
  v.field("isotropy", isotropy, "footprint minor/major above this: round, grasped across the view",
          Limits::range(0.0, 1.0));
  v.field("outer", outer, "grasp the outer end of protruding objects (knobs), not their middle");
  v.field("stack_min_height", stack_min_height,
          "a cluster topped by a horizontal plane this far above is a support (book, tray) for "
          "what stands on it (m; 0 = off; the paper: 1.9 cm)",
          Limits::at_least(0));
  v.field("stack_min_span", stack_min_span, "... when that plane's inliers span this in-plane (m)",
          Limits::at_least(0));
  v.field("max_extent", max_extent, "drop objects whose footprint is longer than this: not hand-sized (m; 0 = keep)",
          Limits::at_least(0));
  v.field("max_distance", max_distance, "drop objects farther from the camera than this: out of reach (m; 0 = keep)",
          Limits::at_least(0));
  v.field("border_margin", border_margin,
          "drop objects with a pixel this close to the border of the valid depth: cut, box unreliable "
          "(px; 0 = keep)",
          Limits::at_least(0));
}
NodeSpec PlaneObjectsNode::spec() {
  return NodeSpec("plane_objects",
                  "Objects on (or protruding from) the plane: inlier hull extruded into a prism, "
                  "grid clustering, in-plane PCA boxes, grasp points on the minor axis.")
      .input(kCloud)
      .input(kPlane)
      .output(kObjects)
      .concurrency(Concurrency::kUnlimited);
}
void PlaneObjectsNode::process(Context& ctx) {
  PlaneObjectsOptions o;
  o.min_height = p_.min_height;
  o.max_height = p_.max_height;
  o.max_gap = p_.max_gap;
  o.min_points = static_cast<std::size_t>(p_.min_points);
  o.top_quantile = p_.top_quantile;
  o.isotropy = p_.isotropy;
  o.outer = p_.outer;
  o.stack_min_height = p_.stack_min_height;
  o.stack_min_span = p_.stack_min_span;
  o.max_extent = p_.max_extent;
  o.max_distance = p_.max_distance;
  o.border_margin = p_.border_margin;
  Objects out = objects_on_plane(ctx.get(kCloud), ctx.get(kPlane), o);
  out.mode = p_.mode;
  ctx.put(kObjects, std::move(out));
}
GRASPFLOW_REGISTER_NODE(PlaneObjectsNode);

NodeSpec ObjectsMergeNode::spec() {
  return NodeSpec("objects_merge", "Passes on the Objects of whichever mode branch ran.")
      .input(kA)
      .input(kB)
      .input(kC)
      .input(kD)
      .output(kObjects)
      .concurrency(Concurrency::kUnlimited);
}
void ObjectsMergeNode::process(Context& ctx) {
  for (const auto* port : {&kA, &kB, &kC, &kD}) {
    if (auto shared = ctx.share_optional(*port)) {
      ctx.put(kObjects, std::move(shared));
      return;
    }
  }
  ctx.put(kObjects, Objects{});
}
GRASPFLOW_REGISTER_NODE(ObjectsMergeNode);

}  // namespace graspflow::perception
