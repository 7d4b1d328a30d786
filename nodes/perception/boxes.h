// Boxes and grasp points: objects on a plane (in-plane PCA) and free objects
// (3D PCA), the paper's two opposing grasp points on the minor axis.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "graspflow/params.h"
#include "messages/messages.h"

namespace graspflow::perception {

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
/// `side_view`: the plane is a support seen edge-on (PlaneEstimate::from_bases),
/// so the object is seen from its side: only its front shows. Its footprint
/// runs across the view as seen and, from the front away from the camera, as
/// deep as it is wide (a square or round base; the unseen depth otherwise
/// pulls the centre onto the front face); it is grasped across the view, as
/// the hand approaches along it.
DetectedObject object_on_plane(const PointCloud& cloud, const std::vector<int>& pixels,
                               const Eigen::Vector3d& normal, double d, double top_quantile,
                               double isotropy = 0.75, bool outer = false,
                               std::optional<double> top_level = std::nullopt, bool side_view = false);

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
/// Index of the object nearest the optical axis, -1 when none.
int target_nearest_axis(const std::vector<DetectedObject>& objects);

}  // namespace graspflow::perception
