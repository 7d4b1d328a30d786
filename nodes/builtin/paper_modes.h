// The paper's modes as plug-in mode rules, and the pot-handle analysis.
//
//   tabletop:   a prominent horizontal plane (outliers/inliers below max_ratio),
//               or a support seen edge-on in front of a prominent vertical
//               plane with objects standing on it (a shelf's board)
//   doorknob:   a prominent vertical plane
//   pot_handle: no prominent plane, and a prominent elongated cluster with a
//               small minor axis, more than min_height above the plane and not
//               supported by it
// A plane is prominent when outliers/inliers < max_ratio (the paper's rule) and its
// inliers span at least min_span in both in-plane directions and bend by at most
// max_curvature (ours: the side of a pot is locally flat enough for RANSAC but
// small and curved).
// Confidence: inliers / (inliers + outliers) for the plane modes (the
// paper's ratio as a confidence); for pot_handle, how near the handle lies to
// where the hand is heading: the wrist camera's optical axis is the hand's
// approach, aimed with an error of about `aim_sigma_deg`, so a handle at angle
// a off the axis scores exp(-a^2 / (2 sigma^2)) (1 on the axis, 0.61 at
// 15 degrees, 0.14 at 30).
//
// The paper consults the pot-handle test only when no plane is prominent: in
// a graph that is the gate's policy (`policy: fallback`, `fallback:
// [pot_handle]`). Under `policy: confidence` the test runs on every frame and
// a handle straight ahead wins over the counter it stands on (a counter in
// view scores 0.7-0.9).
//
// The pot_handle rule finds the handle while scoring and hands it to its
// branch as evidence (`handle`); the branch's handle_object node only fits the
// box. In a graph (graphs/paper.yaml):
//
//   pot_handle: {subgraph: modes/pot_handle.yaml}   # its `handle` input is the rule's evidence
#pragma once

#include <optional>

#include "perception/handle.h"
#include "perception/ransac.h"
#include "perception/support.h"
#include "graspflow/mode.h"

namespace graspflow::perception {

/// Parameters of a plane's prominence, shared by the plane modes and pot_handle.
struct ProminenceParams {
  double max_ratio = 6.0;  ///< prominent when outliers / inliers is below this (80 % hidden: ~5)
  double min_span = 0.12;  ///< ... and the inliers span at least this in-plane (m)
  double max_curvature = 6.5;  ///< ... and bend by at most this (1/m; 6.5 = radius 15 cm)
  void visit(ParamVisitor& v);
  bool prominent(const PlaneEstimate& p) const;
};

/// Ports of the plane mode rules.
struct PlaneModePorts {
  Input<PlaneEstimate> plane{"plane", "most prominent plane, classified"};
};

/// A prominent vertical plane: a knob or handle protrudes from it.
class DoorknobMode final : public ModeRule, public WithPorts<PlaneModePorts> {
 public:
  using Params = ProminenceParams;
  static ModeSpec spec();
  explicit DoorknobMode(const Params& p) : p_(p) {}
  std::optional<double> score(Context& ctx) const override;
  /// No plane can be judged in a cloud with fewer valid points than RANSAC's min_inliers.
  bool judges(Context& ctx) const override;

 private:
  Params p_;
};

/// Ports of TabletopMode.
struct TabletopModePorts {
  Input<PlaneEstimate> plane{"plane", "most prominent plane, classified"};
  OptionalInput<PointCloud> cloud{"cloud", "organized cloud (for a support seen edge-on)"};
  OptionalInput<Gravity> gravity{"gravity", "gravity (for a support seen edge-on)"};
  Output<PlaneEstimate> support{"plane",
                                "the support the objects rest on: the prominent horizontal plane, or "
                                "one inferred from their bases in front of a wall"};
};
/// A prominent horizontal plane; or, in front of a prominent vertical one, a
/// support seen edge-on with objects standing on it (find_base_support: a
/// shelf's board at eye level, where a door's handle stands on nothing).
/// Confidence: the share of the cloud the scene explains, as for the plane
/// (the paper's inliers / all); for the inferred support, the wall's inliers
/// plus the support's and its objects' points, which is more than the
/// doorknob rule's wall alone by exactly what stands on the board.
class TabletopMode final : public ModeRule, public WithPorts<TabletopModePorts> {
 public:
  struct Params {
    ProminenceParams prominence;
    BaseSupportOptions bases;
    void visit(ParamVisitor& v);
  };
  static ModeSpec spec();
  explicit TabletopMode(const Params& p) : p_(p) {}
  std::optional<double> score(Context& ctx) const override;
  bool judges(Context& ctx) const override;

 private:
  Params p_;
};

/// Ports of PotHandleMode.
struct PotHandleModePorts {
  Input<PlaneEstimate> plane{"plane", "most prominent plane, classified"};
  Input<PointCloud> cloud{"cloud", "organized cloud"};
  OptionalInput<Gravity> gravity{"gravity", "gravity, if known"};
  Output<HandleCandidate> handle{"handle", "the handle found while scoring"};
};
class PotHandleMode final : public ModeRule, public WithPorts<PotHandleModePorts> {
 public:
  struct Params {
    HandleOptions handle;
    double aim_sigma_deg = 15.0;  ///< the hand's aiming error about the camera axis
    void visit(ParamVisitor& v);
  };
  static ModeSpec spec();
  explicit PotHandleMode(const Params& p) : p_(p) {}
  std::optional<double> score(Context& ctx) const override;
  /// No handle can be found among fewer valid points than its min_points.
  bool judges(Context& ctx) const override;
  /// How far the handle and the body it sticks out of (their nearest point)
  /// lie beyond the cloud's near limit (min_depth), less the depth noise
  /// there; the rate from the handle's median depth.
  std::optional<Clearance> clearance(Context& ctx) const override;

 private:
  Params p_;
};

/// Ports of HandleObjectNode.
struct HandleObjectPorts {
  Input<PointCloud> cloud{"cloud", "organized cloud"};
  Input<HandleCandidate> handle{"handle", "the pot_handle rule's evidence"};
  Output<Objects> objects{"objects", "the handle (1 object)"};
};
/// Analyser of the pot-handle branch: the handle's axes, box and grasp points.
class HandleObjectNode final : public Node, public WithPorts<HandleObjectPorts> {
 public:
  using Params = NoParams;
  static NodeSpec spec();
  explicit HandleObjectNode(const Params&) {}
  void process(Context& ctx) override;
};

}  // namespace graspflow::perception
