// The paper's modes as plug-in mode rules, and the pot-handle analysis.
//
//   tabletop:   a prominent horizontal plane (outliers/inliers below max_ratio)
//   doorknob:   a prominent vertical plane
//   pot_handle: no prominent plane, and a prominent elongated cluster with a
//               small minor axis, more than min_height above the plane and not
//               supported by it
// A plane is prominent when outliers/inliers < max_ratio (the paper's rule) and its
// inliers span at least min_span in both in-plane directions (ours: a pot's side
// is locally flat but small).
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
  double min_fraction = 0.02;     ///< of the valid points: "prominent"
};

struct HandleCandidate {
  DetectedObject object;
  double fraction = 0.0;
};

/// The most prominent elongated cluster that is not supported by the plane.
std::optional<HandleCandidate> find_handle(const PointCloud& cloud, const PlaneEstimate& plane,
                                           const Gravity& gravity, const HandleOptions& options);

class TabletopMode final : public ModeRule {
 public:
  static constexpr Input<PlaneEstimate> kPlane{"plane", "most prominent plane, classified"};
  struct Params {
    double max_ratio = 3.0;
    double min_span = 0.12;
    void visit(ParamVisitor& v);
  };
  static ModeSpec spec();
  explicit TabletopMode(const Params& p) : p_(p) {}
  std::optional<double> score(const Context& ctx) const override;

 private:
  Params p_;
};

class DoorknobMode final : public ModeRule {
 public:
  static constexpr Input<PlaneEstimate> kPlane{"plane", "most prominent plane, classified"};
  struct Params {
    double max_ratio = 3.0;
    double min_span = 0.12;
    void visit(ParamVisitor& v);
  };
  static ModeSpec spec();
  explicit DoorknobMode(const Params& p) : p_(p) {}
  std::optional<double> score(const Context& ctx) const override;

 private:
  Params p_;
};

class PotHandleMode final : public ModeRule {
 public:
  static constexpr Input<PlaneEstimate> kPlane{"plane", "most prominent plane, classified"};
  static constexpr Input<PointCloud> kCloud{"cloud", "organized cloud"};
  static constexpr OptionalInput<Gravity> kGravity{"gravity", "gravity, if known"};
  struct Params {
    double max_ratio = 3.0;  ///< a plane at least this prominent rules the pot test out
    double min_span = 0.12;  ///< ... and at least this wide (m)
    double min_height = 0.05, max_width = 0.06, min_elongation = 2.5, min_fraction = 0.02;
    void visit(ParamVisitor& v);
    HandleOptions handle() const;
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
  struct Params {
    double min_height = 0.05, max_width = 0.06, min_elongation = 2.5, min_fraction = 0.02;
    void visit(ParamVisitor& v);
  };
  static NodeSpec spec();
  explicit HandleObjectNode(const Params& p) : p_(p) {}
  void process(Context& ctx) override;

 private:
  Params p_;
};

}  // namespace graspflow::perception
