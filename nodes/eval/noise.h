// Planar noise of a camera model (the paper's Figs. 8 and 9): a wall facing
// the camera at each distance, rendered by the simulator with the model's ToF
// noise, a plane fitted to it (ransac_plane, least-squares refined), and the
// distribution of the residuals.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "io/camera_model.h"

namespace graspflow::eval {

struct PlanarNoise {
  double distance = 0.0;            ///< m
  std::size_t points = 0;           ///< residuals measured (valid pixels, all frames)
  double mean_mm = 0.0, std_mm = 0.0;
  double model_std_mm = 0.0;        ///< the camera model's Gaussian std at that distance
  double bin_mm = 1.0, lo_mm = -30.0;
  std::vector<std::size_t> histogram;  ///< residual counts per bin from lo_mm
};

/// One entry per distance; `frames` frames each, deterministic per seed.
std::vector<PlanarNoise> planar_noise(const sources::CameraModel& camera, const std::vector<double>& distances,
                                      int frames, std::uint64_t seed);

}  // namespace graspflow::eval
