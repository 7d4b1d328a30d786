// Where a support surface lies when it is not the most prominent plane.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "graspflow/params.h"
#include "messages/messages.h"

namespace graspflow::perception {

/// The lowest horizontal surface among `points`: their heights h = up . p in
/// bins of `bin` metres; a level is a local-maximum bin that, with its two
/// neighbours, holds at least min_points, and holds `contrast` times as many
/// as each bin two away (a wall spreads evenly over heights, a surface peaks,
/// also where a wall rises from it). Returns the mean height of the level's
/// points (its bin and neighbours); nullopt when there is none.
std::optional<double> lowest_level(const PointCloud& cloud, const std::vector<int>& points,
                                   const Eigen::Vector3d& up, double bin, std::size_t min_points,
                                   double contrast = 2.0);

/// A horizontal support seen edge-on in front of a wall: the board of a
/// shelf at eye level, a bin's floor lip. The wall is the prominent plane and
/// the board shows only as a thin strip of points, too few for a plane of its
/// own, but what stands on it has its base at the strip's top.
struct BaseSupportOptions {
  bool enabled = true;
  double max_protrusion = 0.5;  ///< points this far in front of the wall at most (m)
  double max_gap = 0.02;        ///< grid neighbours farther apart split parts (m)
  std::int64_t min_points = 25; ///< smaller parts stand on nothing
  /// A support's edge seen from a little above is a line a few pixels high
  /// that dropouts (and the veil filter on a grazing top) break into runs
  /// this short; collinear runs are gathered into one support.
  std::int64_t min_piece_points = 5;
  /// The support's part spans at most this in height (m: a board's front
  /// edge and the grazing view of its top, a lip) ...
  double max_thickness = 0.06;
  double min_span = 0.12;       ///< ... and at least this along the wall (m)
  /// An object stands on it when the bottom of its points (their 2 %
  /// height quantile) lies within this of the support's top (their 98 %);
  /// 0 = the wall plane's inlier band (fixed, or from the camera's noise model).
  double base_tolerance = 0.0;
  double max_distance = 1.0;    ///< objects farther from the camera are out of reach (m)
  /// The support runs level within this (deg): gravity's own error, from a
  /// hand's tremor (0.4 mm at 10 Hz is 1.6 m/s^2, 9 deg); the support's plane
  /// is the one through its top line and the wall's normal, not gravity's.
  double max_tilt_deg = 20.0;
  void visit(ParamVisitor& v);
};

/// What find_base_support found: the support as a horizontal plane (normal
/// up, d = -height of its top; its inlier_mask holds the wall's inliers and
/// the support's points, so that the wall above the support is no object and
/// the support's hull reaches back to the wall), how many points stand on it,
/// and how many the hypothesis explains (wall, support, objects).
struct BaseSupport {
  PlaneEstimate plane;
  std::size_t supported_points = 0;
  std::size_t objects = 0;
  std::size_t explained = 0;
};

/// Looks in front of a vertical plane (`wall`) for a thin, wide part whose top
/// is the base of at least one other part standing on it, over it along the
/// wall. `up`: unit, against gravity.
/// nullopt when the wall is not found or nothing stands on such a part.
std::optional<BaseSupport> find_base_support(const PointCloud& cloud, const PlaneEstimate& wall,
                                             const Eigen::Vector3d& up, const BaseSupportOptions& options);

}  // namespace graspflow::perception
