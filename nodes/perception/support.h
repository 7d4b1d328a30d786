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

}  // namespace graspflow::perception
