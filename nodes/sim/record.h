// `graspflow record`: writes a simulated sequence in the TUM layout, with
// groundtruth.jsonl and camera.yaml, so that simulated and recorded data go
// through the same reader.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace graspflow::sources {

struct RecordOptions {
  std::string scene;
  std::string out_dir;
  std::optional<int> frames;
  std::uint64_t seed = 1;
  std::string camera;  ///< "" = the scene's
  bool noise = true;
  int every = 1;  ///< keep every n-th frame: the same trajectory at rate / n
  /// Scenes recorded after `scene` into the same sequence (frame numbers and
  /// stamps continue; the first scene's camera; seed + segment index): the
  /// true mode changes where one ends, for the decision delay.
  std::vector<std::string> then;
  /// "tum": the TUM layout (docs/formats.md §1). "fakenect": a libfreenect
  /// replay dump (io/fakenect_dump.h) for the freenect_source, with
  /// groundtruth.jsonl and camera.yaml beside it; the camera must be 640x480.
  /// "realsense": recording.bag, a RealSense recording (io/realsense_bag.h:
  /// depth in units of 1 / depth_scale, so the frames equal the TUM layout's,
  /// accelerometer and gyroscope), with groundtruth.jsonl and camera.yaml beside it.
  std::string format = "tum";
  /// Replace an existing, non-empty out_dir (false: that is an error). Either
  /// way the sequence is written beside it and moved into place when whole.
  bool overwrite = false;
};

/// Returns the number of frames written; throws on any error.
int record_sequence(const RecordOptions& options);

}  // namespace graspflow::sources
