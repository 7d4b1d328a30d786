// The perception algorithms of the paper (II.C, II.D) as plain functions over
// organized clouds: range image -> cloud, RANSAC plane with least-squares
// refinement, plane orientation against gravity, grid connected components,
// convex hull, and boxes / grasp points of objects on a plane. Neighbourhoods
// come from the image grid, not from kd-trees.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "graspflow/params.h"
#include "perception/messages.h"

namespace graspflow::perception {

// Each options struct below is also its node's parameter struct: `visit`
// names, documents and range-checks every field once (geometry.cc), and the
// node passes it to the algorithm unchanged.

struct CloudOptions {
  double min_range = 0.0;  ///< metres; points nearer are dropped
  double max_range = 1.2;
  int stride = 1;          ///< keep every stride-th pixel in u and v
  void visit(ParamVisitor& v);
};

/// Back-projects valid, unflagged pixels (z > 0, finite, flags == 0) to 3D.
PointCloud cloud_from_depth(const DepthFrame& frame, const CloudOptions& options);

struct RansacOptions {
  double threshold = 0.012;   ///< inlier distance (m)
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

/// The lowest horizontal surface among `points`: their heights h = up . p in
/// bins of `bin` metres; a level is a local-maximum bin that, with its two
/// neighbours, holds at least min_points, and holds `contrast` times as many
/// as each bin two away (a wall spreads evenly over heights, a surface peaks,
/// also where a wall rises from it). Returns the mean height of the level's
/// points (its bin and neighbours); nullopt when there is none.
std::optional<double> lowest_level(const PointCloud& cloud, const std::vector<int>& points,
                                   const Eigen::Vector3d& up, double bin, std::size_t min_points,
                                   double contrast = 2.0);

/// Fills orientation and angle_to_gravity_deg: horizontal when the normal is
/// within tolerance of "up", vertical when within tolerance of 90 degrees.
void classify_orientation(PlaneEstimate& plane, const Gravity& gravity, double tolerance_deg);

/// 8-connected components over the grid among pixels with mask != 0; two
/// neighbours join when their 3D distance is below max_gap. `seeds`: where to
/// look for components (default: every valid pixel); a short list makes a
/// sparse mask cheap on a large grid. Throws std::invalid_argument for an
/// unorganized cloud.
std::vector<std::vector<int>> grid_components(const PointCloud& cloud,
                                              const std::vector<std::uint8_t>& mask,
                                              double max_gap, std::size_t min_points,
                                              const std::vector<int>* seeds = nullptr);

/// Morphology on a grid mask (square structuring element of radius r).
std::vector<std::uint8_t> erode(const std::vector<std::uint8_t>& mask, int width, int height, int r);
std::vector<std::uint8_t> dilate(const std::vector<std::uint8_t>& mask, int width, int height, int r);

/// Convex hull (counter-clockwise) of 2D points; monotone chain.
std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> points);
bool inside_convex(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& p);

/// An orthonormal basis (e1, e2) of the plane with normal n.
void plane_basis(const Eigen::Vector3d& n, Eigen::Vector3d& e1, Eigen::Vector3d& e2);

/// Box of an object resting on (or protruding from) a plane: the in-plane
/// principal axes of its points, its height above the plane, and the grasp
/// points at the centres of the two sides along the minor in-plane axis.
/// Round objects (footprint minor/major above `isotropy`) are grasped across
/// the camera's view, as the hand approaches. `outer`: the grasp sits at the
/// outermost part (a knob on its stem: top - minor/2 from the plane) instead
/// of the middle of an object standing on the plane (top/2).
/// `top_level`: the height of the object's flat top face when known (fitted);
/// otherwise the top_quantile of its heights is taken.
DetectedObject object_on_plane(const PointCloud& cloud, const std::vector<int>& pixels,
                               const Eigen::Vector3d& normal, double d, double top_quantile,
                               double isotropy = 0.75, bool outer = false,
                               std::optional<double> top_level = std::nullopt);

/// Box of a free object by 3D PCA; grasp points along its minor axis taken
/// perpendicular to `up` (parallel to a horizontal support). `hidden_depth`:
/// the object is a bar seen from one side (a handle): its box axes are the
/// major axis, across the view and along the view, and the unseen depth along
/// the view is taken equal to the thickness seen across it (a square
/// cross-section), so that the centre is not pulled onto the visible face.
DetectedObject object_by_pca(const PointCloud& cloud, const std::vector<int>& pixels,
                             const Eigen::Vector3d& up, bool hidden_depth = false);

/// Moves the box's ends along its major axis to lo..hi (offsets from its
/// centre, metres), keeping its cross-section; centre and grasp points follow.
void stretch_major(DetectedObject& object, double lo, double hi, const Eigen::Vector3d& up);

struct PlaneObjectsOptions {
  double min_height = 0.012;   ///< above the plane (m): lower points are plane noise
  double max_height = 0.35;
  double max_gap = 0.02;       ///< grid neighbours farther apart split objects
  std::int64_t min_points = 25;
  double top_quantile = 0.95;  ///< of heights, taken as the object top (robust to noise)
  int hull_stride = 7;         ///< hull from every n-th inlier ...
  std::int64_t hull_points = 4000;  ///< ... and from at most about this many
  double isotropy = 0.75;      ///< footprint minor/major above this: a round object
  bool outer = false;          ///< grasp the outer part (protruding objects)
  // Stacked planes: a cluster topped by a horizontal plane (within
  // top_face_tolerance_deg of the main one) at least stack_min_height above
  // it, its inliers spanning stack_min_span in-plane, with clusters standing
  // on it, is a support (a book, a tray) and those clusters are the objects.
  double stack_min_height = 0.019;  ///< the paper separates stacked planes from 1.9 cm; 0 = off
  double stack_min_span = 0.08;
  double stack_threshold = 0.006;   ///< inlier distance of a top face's plane (m)
  double top_face_tolerance_deg = 10.0;  ///< a top face is this parallel to the plane
  /// A cluster's top is the fitted level of its flat top face when that face
  /// holds this share of its points (else the top_quantile of its heights).
  double top_face_share = 0.3;
  // Graspable candidates only (0 = no limit):
  double max_extent = 0.0;     ///< footprint longer than this (m): not hand-sized
  double max_distance = 0.0;   ///< centre farther from the camera (m): out of reach
  int border_margin = 0;       ///< a pixel this close to the border of the valid depth (px): cut
  void visit(ParamVisitor& v);
};

/// The paper's tabletop analysis: the plane's inlier hull extruded along the
/// normal into a prism, the points inside clustered into objects, a box and
/// grasp points per object, and the target (nearest the optical axis).
Objects objects_on_plane(const PointCloud& cloud, const PlaneEstimate& plane,
                         const PlaneObjectsOptions& options);

/// Index of the object nearest the optical axis, -1 when none.
int target_nearest_axis(const std::vector<DetectedObject>& objects);

}  // namespace graspflow::perception
