// Neighbourhoods from the image grid, not from kd-trees: connected
// components and morphology over an organized cloud's pixels.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "graspflow/params.h"
#include "messages/messages.h"

namespace graspflow::perception {

/// 8-connected components over the grid among pixels with mask != 0; two
/// neighbours join when their 3D distance is below max_gap. `seeds`: where to
/// look for components (default: every valid pixel); a short list makes a
/// sparse mask cheap on a large grid. `bridge_holes`: a pixel without depth
/// (a dropout, a shadow, a dropped mixed pixel) is unknown, not a separator:
/// along each of the 8 directions a pixel also joins the first pixel with
/// depth past a run of pixels without it, under the same max_gap, looking as
/// far as max_gap spans in pixels at its depth (at most 16). Throws
/// std::invalid_argument for an unorganized cloud.
std::vector<std::vector<int>> grid_components(const PointCloud& cloud,
                                              const std::vector<std::uint8_t>& mask,
                                              double max_gap, std::size_t min_points,
                                              const std::vector<int>* seeds = nullptr,
                                              bool bridge_holes = false);

/// Morphology on a grid mask (square structuring element of radius r).
std::vector<std::uint8_t> erode(const std::vector<std::uint8_t>& mask, int width, int height, int r);
std::vector<std::uint8_t> dilate(const std::vector<std::uint8_t>& mask, int width, int height, int r);

}  // namespace graspflow::perception
