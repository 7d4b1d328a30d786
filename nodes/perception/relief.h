// Relief within a plane's inlier band: what stands out of the plane by less
// than the depth noise of one pixel (a cabinet's bar pull 7 mm proud seen by
// a ToF camera with 5 mm of noise) but by many times the noise of a patch's
// mean, as a matched filter sees it.
#pragma once

#include <cstdint>
#include <vector>

#include "graspflow/params.h"
#include "messages/messages.h"

namespace graspflow::perception {

struct ReliefOptions {
  bool enabled = false;
  /// The narrowest relief looked for (m): the filter averages the height over
  /// a square this wide, so noise falls with the square root of its pixels.
  double scale = 0.01;
  /// The plane's local level is the mean height over a square this wide (m):
  /// the fit's own error and slow correlated noise (a ToF camera's wave,
  /// multipath) vary over more than this.
  double background = 0.08;
  /// A pixel is relief when its filtered height above the local level is this
  /// many times the filtered height's spread over the plane (its median
  /// absolute deviation, the frame's own noise after filtering: correlated
  /// noise and smoothing included, which a per-pixel model does not know).
  /// With Gaussian noise 4 passes 3e-5 of the filtered pixels, and a chance
  /// excursion is about one filter square (1 cm^2 at the default scale):
  /// below plane_objects' min_area (3.5 cm^2), so it makes no object.
  double sigmas = 4.0;
  /// ... and its filtered height at least this (m): a handle stands out of
  /// its door enough for a fingertip to hook it (issue 10's flush handles:
  /// 3-8 mm). Less is no grip, and is what a ToF camera's multipath and edge
  /// bleeding leave beside a handle: 1-2 mm, significant but systematic.
  double min_height = 0.003;
  void visit(ParamVisitor& v);
};

/// The filter's radius (px) at depth z for a camera of focal length fx (px).
int relief_radius(const ReliefOptions& options, double fx, double z);

/// Whether a piece of relief (pixels of relief_mask, connected) is more than
/// a chance excursion of the filtered noise, which covers about one filter
/// square: it spans three at its median depth.
bool relief_piece_kept(const PointCloud& cloud, const std::vector<int>& piece,
                       const ReliefOptions& options);

/// Per pixel (the cloud's grid): 1 where the plane's inliers stand
/// significantly out of it towards the camera (ReliefOptions). Empty when
/// disabled or the plane has too few inliers to judge.
std::vector<std::uint8_t> relief_mask(const PointCloud& cloud, const PlaneEstimate& plane,
                                      const ReliefOptions& options);

}  // namespace graspflow::perception
