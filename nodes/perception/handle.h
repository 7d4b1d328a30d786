// The pot-handle test and box: the thin, elongated part of what stands above
// the support (an opening in the image removes the pot's body), and the
// handle's box grown back over its root.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "graspflow/params.h"
#include "messages/messages.h"

namespace graspflow::perception {

/// What the handle test found: the thin, elongated part, and what the box
/// fit needs to grow it back over its root.
struct HandleCandidate {
  std::vector<int> pixels;         ///< the thin part's pixels
  double fraction = 0.0;           ///< its share of the valid points
  /// Depth (m) of the nearest point of the handle and of the body it sticks
  /// out of (joined to it in the image): how near the evidence comes.
  double nearest = 0.0;
  double depth = 0.0;              ///< the thin part's median depth (m)
  Vec3 centre{0, 0, 0};            ///< the thin part's box centre (camera frame, m)
  std::vector<std::uint8_t> above; ///< per pixel: above the support (candidates for its root)
  Vec3 up{0, -1, 0};               ///< up in the camera frame (gravity, or the image's up)
  double reach = 0.0;              ///< the root may extend this far beyond the thin part's ends (m)
  double tube = 0.0;               ///< ... within this distance of its axis (m)
};

}  // namespace graspflow::perception

GRASPFLOW_MESSAGE(graspflow::perception::HandleCandidate, "HandleCandidate");

namespace graspflow::perception {

}  // namespace graspflow::perception

namespace graspflow::perception {

struct HandleOptions {
  double min_height = 0.05;       ///< above the support (m), when one is known
  double max_gap = 0.015;         ///< grid neighbours farther apart split candidates (m)
  std::int64_t min_points = 40;
  double min_elongation = 2.5;    ///< length / width, from the std along the major and middle axes
  double max_width = 0.06;        ///< width across it (m, from its spread): "a small minor axis"
  /// Length along it (m, from its spread): what a hand closes around. A
  /// pot's handle is ~10-15 cm, a frying pan's ~20 cm; a bin's rim or a
  /// shelf's edge is longer.
  double max_length = 0.25;
  double thin = 0.035;            ///< parts thinner than this (m) in the image are candidates
  double min_fraction = 0.0;      ///< of the valid points (0: off; min_points and min_share measure size)
  double min_share = 0.03;        ///< of the points above the support: prominent among them
  double max_share = 0.5;         ///< of the points above the support: it sticks out of a body
  double level_bin = 0.01;        ///< height bins (m) when looking for the support's level
  double level_contrast = 2.0;    ///< a level's bin holds this many times the bins 2 away
  void visit(ParamVisitor& v);
};

/// The depth noise band at depth z: 2.5 sigma of the camera's model there (as
/// RANSAC's band), or the plane's band when the camera gives no model.
double noise_band(const PointCloud& cloud, const PlaneEstimate& plane, double z);

/// The most prominent thin, elongated part that is not supported by the
/// plane (nullopt: none).
std::optional<HandleCandidate> find_handle(const PointCloud& cloud, const PlaneEstimate& plane,
                                           const Gravity& gravity, const HandleOptions& options);

/// The handle's box and grasp points: PCA axes of the thin part with a
/// square cross-section (only its front is seen), its length stretched over
/// the root the opening removed.
DetectedObject handle_box(const PointCloud& cloud, const HandleCandidate& candidate);

}  // namespace graspflow::perception
