// Convex hulls of 2D point sets.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "graspflow/params.h"
#include "messages/messages.h"

namespace graspflow::perception {

/// Convex hull (counter-clockwise) of 2D points; monotone chain.
std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> points);
bool inside_convex(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& p);
/// How far `p` lies inside a counter-clockwise convex hull: its distance to
/// the nearest edge's line, negative outside; -infinity for fewer than 3 points.
double depth_in_convex(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& p);

}  // namespace graspflow::perception
