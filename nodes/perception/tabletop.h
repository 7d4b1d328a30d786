// The paper's tabletop analysis as a small pipeline over the algorithms
// above: hull prism over the plane, grid clusters, stacked supports, boxes.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "graspflow/params.h"
#include "messages/messages.h"
#include "perception/boxes.h"
#include "perception/ransac.h"
#include "perception/relief.h"

namespace graspflow::perception {

struct PlaneObjectsOptions {
  double min_height = 0.012;   ///< above the plane (m): lower points are plane noise
  double max_height = 0.35;
  double max_gap = 0.02;       ///< grid neighbours farther apart split objects
  /// Pixels without depth between two parts do not split them (grid_components' bridge_holes).
  bool bridge_holes = false;
  std::int64_t min_points = 25;
  /// Smaller clusters are dropped: their visible area, each point counted
  /// with its pixel's footprint z^2 / (fx fy) (m^2), so the limit means the
  /// same at any resolution and range (25 points of a 160x120 camera at 30 cm
  /// are 3.5 cm^2; at 640x480 and 1 m, 3.5 cm^2 is ~100 points).
  double min_area = 3.5e-4;
  double top_quantile = 0.95;  ///< of heights, taken as the object top (robust to noise)
  int hull_stride = 7;         ///< hull from every n-th inlier ...
  std::int64_t hull_points = 4000;  ///< ... and from at most about this many
  /// ... of the inliers' image-connected pieces holding at least this share
  /// of them (0 = all): a coplanar scrap far off (the floor a tote stands
  /// on, seen past its wall) does not stretch the hull over what lies between.
  double hull_min_share = 0.01;
  double isotropy = 0.75;      ///< footprint minor/major above this: a round object
  bool outer = false;          ///< grasp the outer part (protruding objects)
  // Stacked planes: a cluster topped by a horizontal plane (within
  // top_face_tolerance_deg of the main one) at least stack_min_height above
  // it, its inliers spanning stack_min_span in-plane, with clusters standing
  // on it, is a support (a book, a tray) and those clusters are the objects.
  double stack_min_height = 0.019;  ///< the paper separates stacked planes from 1.9 cm; 0 = off
  double stack_min_span = 0.08;
  double stack_threshold = 0.006;   ///< inlier distance of a top face's plane (m)
  /// ... and that face is a surface: occupied / (occupied + enclosed holes)
  /// at least this (a tray with a mug on it ~0.8; the rim of a mug or a
  /// bowl, a ring around a hole, ~0.2-0.4).
  double stack_min_coverage = 0.5;
  double top_face_tolerance_deg = 10.0;  ///< a top face is this parallel to the plane
  /// A cluster's top is the fitted level of its flat top face when that face
  /// holds this share of its points (else the top_quantile of its heights).
  double top_face_share = 0.3;
  // Graspable candidates only (0 = no limit):
  double max_extent = 0.0;     ///< footprint longer than this (m): not hand-sized
  double max_distance = 0.0;   ///< centre farther from the camera (m): out of reach
  int border_margin = 0;       ///< a pixel this close to the border of the valid depth (px): cut
  /// A cluster that is a flat sheet (at least this share of it on one plane)
  /// whose plane goes on outside the analysed volume (below the plane, above
  /// max_height, outside the hull) over at least as many points nearby as it
  /// holds inside is a piece of a larger surface cut by the prism (the floor
  /// at a door's foot, a wall at a table's edge), not an object (0 = keep).
  double surface_share = 0.0;
  /// A cluster that is one vertical sheet (its spread along its thinnest
  /// principal axis, horizontal within wall_tilt_deg, at most this share of
  /// the spread along its middle one) standing along the support's edge (90 %
  /// of its footprint within wall_edge of the support's hull boundary) is a
  /// wall: a tote's, a bin's, a cabinet's side. An object standing on the
  /// support has support around it, and one seen from above shows its top or
  /// a second face (0 = keep).
  double wall_flatness = 0.0;
  double wall_tilt_deg = 20.0;
  double wall_edge = 0.05;
  /// A cluster that goes on without a gap (max_gap) into points the prism
  /// left out, above max_height or out past the support's hull where the
  /// support does not lie behind them (their line of sight meets the plane
  /// outside the hull too), and that rise above its own top, over at least
  /// this share of its own points, is the foot of something that does not
  /// rest on the support: a tote's or a bin's wall leaning out, a robot's
  /// arm, a wall behind a desk (0 = keep).
  double beyond_share = 0.0;
  /// A surface standing just out of the plane's band (a plate 3 sigma up)
  /// crosses min_height only at its noise's peaks: it breaks into sparse
  /// clusters. Clusters whose median height lies within the noise band (2.5
  /// sigma at their depth) of min_height are joined where the pixels between
  /// them stand at least half min_height up: the pieces of one surface, a
  /// third of the crowded table's false detections. Never a cluster standing
  /// clear of the cut. Only with the camera's noise model (a fixed band says
  /// nothing of where the noise's peaks reach).
  bool low_join = false;
  /// Relief within the inlier band joins what stands above min_height.
  ReliefOptions relief;
  void visit(ParamVisitor& v);
};

/// The paper's tabletop analysis: the plane's inlier hull extruded along the
/// normal into a prism, the points inside clustered into objects, a box and
/// grasp points per object, and the target (nearest the optical axis).
Objects objects_on_plane(const PointCloud& cloud, const PlaneEstimate& plane,
                         const PlaneObjectsOptions& options);

}  // namespace graspflow::perception
