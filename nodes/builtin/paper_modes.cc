#include "builtin/paper_modes.h"

#include <algorithm>
#include <cmath>

#include "graspflow/registry.h"

namespace graspflow::perception {

using Eigen::Vector3d;

void ProminenceParams::visit(ParamVisitor& v) {
  v.field("max_ratio", max_ratio, "plane prominent when outliers/inliers is below this",
          Limits::at_least(0));
  v.field("min_span", min_span, "... and its inliers span at least this in-plane (m)",
          Limits::at_least(0));
  v.field("max_curvature", max_curvature,
          "... and its inliers bend by at most this (1/m): a pot's side is not a door",
          Limits::at_least(0));
}
bool ProminenceParams::prominent(const PlaneEstimate& p) const {
  return p.found && p.ratio() < max_ratio && p.span[1] >= min_span &&
         p.curvature <= max_curvature;
}

namespace {
double plane_confidence(const PlaneEstimate& p) { return 1.0 / (1.0 + p.ratio()); }
}  // namespace

ModeSpec DoorknobMode::spec() {
  return ModeSpec("doorknob", "A prominent vertical plane: a knob or handle protrudes from it.");
}
std::optional<double> DoorknobMode::score(Context& ctx) const {
  const PlaneEstimate& p = ctx.get(kPorts.plane);
  if (!p_.prominent(p) || p.orientation != Orientation::kVertical) return std::nullopt;
  return plane_confidence(p);
}
bool DoorknobMode::judges(Context& ctx) const { return ctx.get(kPorts.plane).enough_points; }
GRASPFLOW_REGISTER_MODE(DoorknobMode);

void TabletopMode::Params::visit(ParamVisitor& v) {
  prominence.visit(v);
  bases.visit(v);
}
ModeSpec TabletopMode::spec() {
  return ModeSpec("tabletop",
                  "A prominent horizontal plane: objects rest on a table. Or a prominent vertical "
                  "plane with a support seen edge-on in front of it that objects stand on (a "
                  "shelf's board at eye level); confidence: the share of the points explained. "
                  "Hands the support to its branch as `plane`.");
}
std::optional<double> TabletopMode::score(Context& ctx) const {
  const PlaneEstimate& p = ctx.get(kPorts.plane);
  if (!p_.prominence.prominent(p)) return std::nullopt;
  if (p.orientation == Orientation::kHorizontal) {
    ctx.put(kPorts.support, ctx.share(kPorts.plane));
    return plane_confidence(p);
  }
  const PointCloud* cloud = ctx.get_if(kPorts.cloud);
  const Gravity* g = ctx.get_if(kPorts.gravity);
  if (p.orientation != Orientation::kVertical || cloud == nullptr || g == nullptr || !g->known)
    return std::nullopt;
  const Vector3d up = -Vector3d(g->down[0], g->down[1], g->down[2]).normalized();
  auto found = find_base_support(*cloud, p, up, p_.bases);
  if (!found) return std::nullopt;
  const double total = static_cast<double>(p.inliers + p.outliers);
  const double confidence = static_cast<double>(found->explained) / std::max(1.0, total);
  ctx.put(kPorts.support, std::move(found->plane));
  return confidence;
}
bool TabletopMode::judges(Context& ctx) const { return ctx.get(kPorts.plane).enough_points; }
GRASPFLOW_REGISTER_MODE(TabletopMode);

void PotHandleMode::Params::visit(ParamVisitor& v) {
  handle.visit(v);
  v.field("aim_sigma_deg", aim_sigma_deg,
          "the hand's aiming error about the camera axis (deg): a handle this far off the axis "
          "scores 0.61",
          Limits::range(0.1, 90));
}

ModeSpec PotHandleMode::spec() {
  return ModeSpec("pot_handle",
                  "A prominent elongated cluster with a small minor axis, above a plane but not "
                  "supported by it; confidence: how near it lies to the camera axis (where the "
                  "hand is heading). Hands the handle to its branch.");
}
std::optional<double> PotHandleMode::score(Context& ctx) const {
  const PlaneEstimate& p = ctx.get(kPorts.plane);
  const Gravity* g = ctx.get_if(kPorts.gravity);
  auto h = find_handle(ctx.get(kPorts.cloud), p, g ? *g : Gravity{}, p_.handle);
  if (!h) return std::nullopt;
  const Vector3d c(h->centre[0], h->centre[1], h->centre[2]);
  if (c.norm() <= 0) return std::nullopt;
  const double off = std::acos(std::clamp(c.z() / c.norm(), -1.0, 1.0));
  const double sigma = p_.aim_sigma_deg * M_PI / 180.0;
  ctx.put(kPorts.handle, std::move(*h));
  return std::exp(-0.5 * off * off / (sigma * sigma));
}
bool PotHandleMode::judges(Context& ctx) const {
  const PlaneEstimate& p = ctx.get(kPorts.plane);  // counts every valid point of the cloud
  return static_cast<std::int64_t>(p.inliers + p.outliers) >= p_.handle.min_points;
}
std::optional<Clearance> PotHandleMode::clearance(Context& ctx) const {
  const HandleCandidate* h = ctx.written(kPorts.handle);
  const PointCloud& c = ctx.get(kPorts.cloud);
  if (h == nullptr || !(h->nearest > 0) || !(c.min_depth > 0)) return std::nullopt;
  // Within the depth noise of the near limit it reaches the limit.
  const double band = noise_band(c, ctx.get(kPorts.plane), c.min_depth);
  return Clearance{h->nearest - static_cast<double>(c.min_depth) - band, h->depth};
}
GRASPFLOW_REGISTER_MODE(PotHandleMode);

NodeSpec HandleObjectNode::spec() {
  return NodeSpec("handle_object",
                  "Pot-handle analysis: the handle's PCA axes, box and grasp points along its "
                  "minor axis parallel to the support, from the pot_handle rule's evidence.")
      .concurrency(Concurrency::kUnlimited)
      .example(R"(- id: handle
  type: handle_object
  inputs: {cloud: cloud/cloud, handle: gate/pot_handle.handle})");
}
void HandleObjectNode::process(Context& ctx) {
  Objects out;
  out.objects.push_back(handle_box(ctx.get(kPorts.cloud), ctx.get(kPorts.handle)));
  out.target = 0;
  ctx.put(kPorts.objects, std::move(out));
}
GRASPFLOW_REGISTER_NODE(HandleObjectNode);

}  // namespace graspflow::perception
