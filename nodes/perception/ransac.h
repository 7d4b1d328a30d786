// The most prominent plane: RANSAC with least-squares refinement, its
// in-plane span and curvature (is it a door or the side of a pot?), and its
// orientation against gravity.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "graspflow/params.h"
#include "messages/messages.h"

namespace graspflow::perception {

struct RansacOptions {
  double threshold = 0.012;   ///< inlier distance (m); 0 = from the camera's depth noise
  double threshold_sigmas = 2.5;       ///< threshold 0: this many sigma(z) at the median depth
  double fallback_threshold = 0.012;   ///< threshold 0 without a noise model: the first pass's band
  /// Where threshold 0 takes the depth noise from: "model" the camera's
  /// model, else fallback_threshold (the default: see docs/sensors.md,
  /// "Without a model", for what measuring gave); "auto" the camera's model,
  /// else measured; "estimate" measured even when the camera gives a model. Measured: after
  /// a first pass with fallback_threshold, the band is threshold_sigmas x the
  /// found plane's own residual scale (residual_scale), between
  /// min_threshold and max_widening first-pass bands; a narrower band
  /// refits the plane, a wider one recounts it.
  std::string noise = "model";
  double min_threshold = 0.002;        ///< ... at least this (m)
  double max_widening = 1.0;           ///< ... at most this many first-pass bands (1: only narrower)
  int iterations = 150;       ///< at most this many hypotheses
  double confidence = 0.999;  ///< stop once a better plane is this unlikely (adaptive RANSAC)
  int sample_stride = 3;      ///< hypotheses drawn from every n-th valid point
  int score_stride = 4;       ///< hypotheses scored on every n-th valid point ...
  std::int64_t max_score_points = 4096;  ///< ... but on at most about this many (large images)
  std::int64_t min_inliers = 200;
  std::int64_t seed = 1;      ///< the ransac_plane node mixes in the frame number
  /// Gravity hint (the node sets `up` from gravity): every third hypothesis is
  /// horizontal through one sampled point and every third vertical through
  /// two, so that a table with few visible points (80 % hidden: ~1 % of
  /// 3-point samples are all on it) is still hit. The least-squares refit
  /// takes the normal from the data, not from the hint.
  bool gravity_hypotheses = false;
  // Shape of the plane (PlaneEstimate::span, ::curvature).
  std::int64_t span_points = 1024;  ///< in-plane extent from about this many inliers
  int curvature_tiles_u = 5;        ///< curvature: one quadric per image tile, in a u x v grid
  int curvature_tiles_v = 4;
  std::int64_t curvature_tile_points = 128;  ///< ... fitted to about this many of a tile's inliers
  std::int64_t curvature_min_points = 30;    ///< ... tiles with fewer inliers say nothing
  void visit(ParamVisitor& v);
};

/// What a RANSAC run may assume beyond the data (set by the caller, not a
/// parameter): a required normal direction, or gravity for hypotheses.
struct PlaneConstraint {
  /// When set (unit), only planes whose normal is within axis_tolerance_deg of
  /// it are hypothesised (a horizontal support: axis = up).
  std::optional<Eigen::Vector3d> axis;
  double axis_tolerance_deg = 10.0;
  /// "Up" (unit; ignored with `axis`), used when options.gravity_hypotheses.
  std::optional<Eigen::Vector3d> up;
};

/// Most prominent plane by RANSAC, refined by least squares over its inliers;
/// inliers/outliers counted over all valid points. `found` is false when the
/// cloud is too small or no plane reaches min_inliers.
PlaneEstimate ransac_plane(const PointCloud& cloud, const RansacOptions& options,
                           const PlaneConstraint& constraint = {});
/// The same over a subset of the cloud's valid points (indices into points).
PlaneEstimate ransac_plane(const PointCloud& cloud, const std::vector<int>& points,
                           const RansacOptions& options, const PlaneConstraint& constraint = {});

/// The inlier distance ransac_plane uses: options.threshold, or with 0
/// threshold_sigmas x the cloud's camera noise sigma(z) at the points' median
/// depth, or fallback_threshold when the camera has no noise model (the
/// first pass when the noise is measured).
double inlier_band(const PointCloud& cloud, const std::vector<int>& points, const RansacOptions& options);

/// The support the hand is heading for: the wrist camera's optical axis is the
/// hand's approach. When, of the points within aim_deg of the axis, more lie
/// off the found plane on the camera's side than on it, and a plane parallel
/// to it (within parallel_tolerance_deg) holds more of them than the found
/// plane does, lies at least min_separation in front of it and spans at least
/// min_span across the whole view, that nearer plane is the one (a table seen
/// with the floor around it by a wide field of view; the floor has more
/// points). Nearer planes within min_separation (a book, a tray, an object's
/// flat top) are the mode analysers' business: their stacked supports.
/// Else the found plane, unchanged.
struct AimOptions {
  double aim_deg = 0.0;  ///< 0: off
  double parallel_tolerance_deg = 10.0;
  double min_span = 0.12;
  double min_separation = 0.35;
};
PlaneEstimate aimed_plane(const PointCloud& cloud, PlaneEstimate found, const RansacOptions& options,
                          const AimOptions& aim);
/// A horizontal plane that the camera is below (its camera side faces down
/// along `up`: a board's underside, a ceiling) holds nothing the hand can put
/// its fingers round from here. The most prominent plane among the other
/// points (RANSAC over them, counted over the whole view) is the one, when
/// there is one; else the found plane. `tolerance_deg`: horizontal within this.
PlaneEstimate below_ceiling(const PointCloud& cloud, PlaneEstimate found, const RansacOptions& options,
                            const Eigen::Vector3d& up, double tolerance_deg, const PlaneConstraint& constraint = {});
/// The plane's pose fitted robustly, for a use that needs where the plane is
/// more precisely than the segmentation needs which points are on it (the
/// tracker measures the camera's motion from it): least squares with Tukey
/// biweights w = (1 - (r/band)^2)^2 of each inlier's residual r, `iterations`
/// times from the estimate's own plane, over at most about `max_points` of its
/// inliers taken evenly through the image. The plain refit weighs every point
/// within the band alike, and what stands in the band (a plate 15 mm high, the
/// foot of an object, a rim) pulls it, by another amount each frame as RANSAC's
/// inlier set changes. nullopt: not found, or fewer than 3 points weigh.
struct PlanePose {
  Vec3 normal{0, 0, 1};  ///< unit, oriented as the estimate's
  double d = 0;          ///< n.x + d = 0
};
std::optional<PlanePose> robust_plane_pose(const PointCloud& cloud, const PlaneEstimate& plane,
                                           std::size_t max_points = 2000, int iterations = 3);

/// Refines the plane (normal, d) over `points` and fills `out` (band given in
/// out.band): least squares over its inliers, inlier mask and counts, span,
/// curvature.
/// refine false: the plane as given, only recounted.
void finish_plane(const PointCloud& cloud, const std::vector<int>& points, const RansacOptions& options,
                  const Eigen::Vector3d& normal, double d, PlaneEstimate& out, bool refine = true);

/// Depth noise of a plane seen by an unknown camera, as the RANSAC band needs
/// it: the robust scale of the residuals n.p + d within +-window of the
/// plane (up to ~max_points of them, spread evenly), from their median
/// absolute deviation about their median, corrected for the truncation at
/// the window (a normal truncated at 1.3 sigma has a MAD of 0.54 sigma, not
/// 0.67): robust to what stands on the plane, and measurable up to about the
/// window. 0 when too few points, 10 x window when they are uniform in it.
double residual_scale(const PointCloud& cloud, const std::vector<int>& points, const Eigen::Vector3d& normal,
                      double d, double window, std::size_t max_points = 8192);

/// Fills orientation and angle_to_gravity_deg: horizontal when the normal is
/// within tolerance of "up", vertical when within tolerance of 90 degrees.
void classify_orientation(PlaneEstimate& plane, const Gravity& gravity, double tolerance_deg);

}  // namespace graspflow::perception
