// The paper's modes as plug-in mode rules, and the pot-handle analysis.
//
//   tabletop:   a prominent horizontal plane (outliers/inliers below max_ratio)
//   doorknob:   a prominent vertical plane
//   pot_handle: no prominent plane, and a prominent elongated cluster with a
//               small minor axis, more than min_height above the plane and not
//               supported by it
// A plane is prominent when outliers/inliers < max_ratio (the paper's rule) and its
// inliers span at least min_span in both in-plane directions and bend by at most
// max_curvature (ours: the side of a pot is locally flat enough for RANSAC but
// small and curved).
// Confidence: inliers / (inliers + outliers) for the plane modes; the
// handle's share of the valid points (scaled) for pot_handle.
#pragma once

#include <optional>

#include "geometry.h"
#include "graspflow/mode.h"

namespace graspflow::perception {

struct HandleOptions {
  double min_height = 0.05;       ///< above the plane (m), when a plane is known
  double max_gap = 0.015;
  std::size_t min_points = 40;
  double min_elongation = 2.5;    ///< major / middle extent
  double max_width = 0.06;        ///< middle extent (m): "a small minor axis"
  double thin = 0.035;            ///< parts thinner than this (m) in the image are candidates
  double min_fraction = 0.02;     ///< of the valid points: "prominent"
  double level_bin = 0.01;        ///< height bins (m) when looking for the support's level
};

struct HandleCandidate {
  DetectedObject object;
  double fraction = 0.0;
};

/// The most prominent elongated cluster that is not supported by the plane.
std::optional<HandleCandidate> find_handle(const PointCloud& cloud, const PlaneEstimate& plane,
                                           const Gravity& gravity, const HandleOptions& options);

/// Parameters of a plane's prominence, shared by the plane modes and pot_handle.
struct ProminenceParams {
  double max_ratio = 6.0;  ///< prominent when outliers / inliers is below this (80 % hidden: ~5)
  double min_span = 0.12;  ///< ... and the inliers span at least this in-plane (m)
  double max_curvature = 6.5;  ///< ... and bend by at most this (1/m; 6.5 = radius 15 cm)
  void visit(ParamVisitor& v);
  bool prominent(const PlaneEstimate& p) const;
};

/// Parameters of the handle test, shared by the pot_handle rule and analyser.
struct HandleParams {
  double min_height = 0.05, max_width = 0.06, thin = 0.035, min_elongation = 2.5, min_fraction = 0.02;
  void visit(ParamVisitor& v);
  HandleOptions options() const;
};

/// A prominent plane of one orientation (tabletop: horizontal; doorknob: vertical).
template <class Kind>
class PlaneModeRule final : public ModeRule {
 public:
  static constexpr Input<PlaneEstimate> kPlane{"plane", "most prominent plane, classified"};
  using Params = ProminenceParams;
  static ModeSpec spec() { return ModeSpec(Kind::kName, Kind::kDoc).input(kPlane); }
  explicit PlaneModeRule(const Params& p) : p_(p) {}
  std::optional<double> score(const Context& ctx) const override {
    const PlaneEstimate& p = ctx.get(kPlane);
    if (!p_.prominent(p) || p.orientation != Kind::kOrientation) return std::nullopt;
    return 1.0 / (1.0 + p.ratio());
  }

 private:
  Params p_;
};

struct TabletopKind {
  static constexpr const char* kName = "tabletop";
  static constexpr const char* kOrientation = "horizontal";
  static constexpr const char* kDoc = "A prominent horizontal plane: objects rest on a table.";
};
struct DoorknobKind {
  static constexpr const char* kName = "doorknob";
  static constexpr const char* kOrientation = "vertical";
  static constexpr const char* kDoc =
      "A prominent vertical plane: a knob or handle protrudes from it.";
};
using TabletopMode = PlaneModeRule<TabletopKind>;
using DoorknobMode = PlaneModeRule<DoorknobKind>;

class PotHandleMode final : public ModeRule {
 public:
  static constexpr Input<PlaneEstimate> kPlane{"plane", "most prominent plane, classified"};
  static constexpr Input<PointCloud> kCloud{"cloud", "organized cloud"};
  static constexpr OptionalInput<Gravity> kGravity{"gravity", "gravity, if known"};
  struct Params {
    ProminenceParams plane;  ///< a plane this prominent rules the pot test out
    HandleParams handle;
    void visit(ParamVisitor& v) {
      plane.visit(v);
      handle.visit(v);
    }
  };
  static ModeSpec spec();
  explicit PotHandleMode(const Params& p) : p_(p) {}
  std::optional<double> score(const Context& ctx) const override;

 private:
  Params p_;
};

/// Analyser of the pot-handle branch: the handle's axes, box and grasp points.
class HandleObjectNode final : public Node {
 public:
  static constexpr Input<PointCloud> kCloud{"cloud", "organized cloud"};
  static constexpr Input<PlaneEstimate> kPlane{"plane", "most prominent plane"};
  static constexpr OptionalInput<Gravity> kGravity{"gravity", "gravity, if known"};
  static constexpr Output<Objects> kObjects{"objects", "the handle (0 or 1 object)"};
  using Params = HandleParams;
  static NodeSpec spec();
  explicit HandleObjectNode(const Params& p) : p_(p) {}
  void process(Context& ctx) override;

 private:
  Params p_;
};

}  // namespace graspflow::perception
