// A small SVG line-plot writer for evaluation reports (no plotting library
// on the target machines): linear axes with ticks, one polyline with markers
// per series, a legend.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace graspflow::eval {

struct Series {
  std::string name;
  std::vector<std::pair<double, double>> points;  ///< (x, y), drawn in x order
};

struct PlotSpec {
  std::string title, x_label, y_label;
  double y_min = 0.0;   ///< the y axis starts here (0: errors and shares are >= 0)
  double y_max = -1.0;  ///< < y_min: from the data
};

/// The plot as a standalone SVG document (640 x 400).
std::string line_plot_svg(const PlotSpec& spec, const std::vector<Series>& series);

/// "Nice" tick positions covering [lo, hi] (about `count` of them).
std::vector<double> nice_ticks(double lo, double hi, int count = 5);

}  // namespace graspflow::eval
