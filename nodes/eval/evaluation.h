// Evaluation of a graph's results against ground truth (docs/formats.md §3): the mode
// confusion matrix and per-mode accuracy, object recall and precision, grasp position and
// width errors (median, p95; the width is the paper's caliper measure), the
// grasp error against distance (the paper's Fig. 7), and the decision delay
// after the true mode changes. Used by `graspflow eval` and the regression
// tests; plain data in, plain data out.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "graspflow/node.h"
#include "messages/messages.h"

namespace graspflow::eval {

struct EvalOptions {
  double match_radius = 0.05;      ///< a ground-truth object is found when an estimate's centre is this near (m)
  double distance_bin = 0.1;       ///< width of the distance bins of the error table (m)
  /// A detection not matched to a graded object is on an ungraded thing
  /// (GroundTruth::others) when its centre lies in that thing's box grown by
  /// this much (m): the centre of a visible part lies in the solid, give or
  /// take the depth noise.
  double other_margin = 0.01;
  /// Intent: frames whose ground truth names the target, with the camera
  /// within this distance of the target's centre (m: the last 30 cm of the
  /// approach), score whether the estimate's `target` is that object.
  double intent_range = 0.3;
  /// Objects are graded within this distance of the camera (m; 0 = all): the
  /// paper's working range, a reaching hand's 1 m (the real development set's
  /// scorer grades the same). Ground-truth objects and detections farther
  /// away count neither way; the camera may see the room behind to 4 m.
  double object_range = 1.0;
};

/// Euclidean distance (m).
double dist(const Vec3& a, const Vec3& b);

/// Grasp position error (m): the worse of the two point errors, for the better
/// of the two pairings of estimated and true points.
double grasp_error(const std::array<Vec3, 2>& estimated, const std::array<Vec3, 2>& truth);

/// Median and 95th percentile of a sample (both 0, n = 0 when empty).
struct Stats {
  std::size_t n = 0;
  double median = 0.0, p95 = 0.0, max = 0.0;
  static Stats of(std::vector<double> values);
};

/// One sequence's (or the whole suite's) figures.
struct EvalReport {
  std::string name;
  std::string paper;  ///< the paper's figure for this experiment, for the report ("" = none)
  std::size_t frames = 0;
  /// confusion[true mode][estimated mode] = frames.
  std::map<std::string, std::map<std::string, std::size_t>> confusion;
  std::map<std::string, std::size_t> outcomes;  ///< processed / gated / dropped / failed
  std::size_t truth_objects = 0, found_objects = 0;  ///< for recall
  /// For precision: objects detected on frames with ground truth. Those
  /// matched to a true object are found_objects (one to one: a second
  /// fragment of one object is a false detection).
  std::size_t detections = 0;
  /// Detections on an ungraded real thing (one per thing and frame): true
  /// detections that find nothing graded.
  std::size_t on_others = 0;
  /// Ground-truth objects and detections beyond EvalOptions::object_range: not graded.
  std::size_t truth_beyond_range = 0;
  std::size_t detections_beyond_range = 0;
  /// Intent: frames within intent_range of the true target, and those whose
  /// estimated target is the one matched to it.
  std::size_t intent_frames = 0, intent_right = 0;
  double intent() const;  ///< intent_right / intent_frames; -1 when none
  std::vector<double> grasp_error_mm;   ///< per found object: the worse of the two points
  std::vector<double> width_error_mm;   ///< per found object: |est width - true width|
  std::vector<double> distance_m;       ///< per found object: its distance from the camera
  /// Grasp-point jitter: per grasp point of an object found in two frames in
  /// a row, |change of its error vector| / sqrt(2) (mm): the frame-to-frame
  /// noise of the points, with the object's and the camera's motion (in the
  /// ground truth) taken out.
  std::vector<double> grasp_jitter_mm;
  std::vector<double> delay_frames, delay_ms;  ///< per true-mode change: until the first right frame
  std::size_t never_decided = 0;        ///< true-mode changes never followed by a right frame
  /// Frames whose decided mode differs from the previous frame's (the first
  /// frame's from 'none'), and those of them into a mode other than the
  /// true one (flicker); the same for the raw per-frame decision.
  std::size_t switches = 0, spurious_switches = 0;
  std::size_t raw_switches = 0, raw_spurious_switches = 0;
  std::size_t raw_right = 0;            ///< frames with ground truth whose raw decision is right
  double raw_accuracy() const;          ///< raw_right / frames with ground truth; -1 when none
  std::vector<double> latency_ms;       ///< per frame
  std::vector<double> support_hidden;   ///< per frame with it in the ground truth (0-1)

  double accuracy(const std::string& mode) const;  ///< right / frames of that true mode; -1 when none
  double overall_accuracy() const;
  double recall() const;
  /// Matching is one to one: graded objects found plus ungraded things detected.
  std::size_t true_detections() const { return found_objects + on_others; }
  double precision() const;  ///< true_detections / detections; -1 when nothing was detected
  void merge(const EvalReport& other);  ///< pools the samples (the suite's total)
};

/// Accumulates frames of one sequence, in frame order.
class Evaluator {
 public:
  explicit Evaluator(std::string name, EvalOptions options = {});
  /// `objects` / `truth` may be null (the branch did not run; no ground truth).
  void add(const FrameRecord& frame, const Objects* objects,
           const GroundTruth* truth);
  const EvalReport& report() const { return report_; }
  EvalReport finish();

 private:
  void count_on_others(const GroundTruth& truth, const Objects& objects, const std::vector<bool>& used);
  EvalReport report_;
  EvalOptions options_;
  std::string last_truth_;
  std::string last_mode_ = "none", last_raw_ = "none";
  /// Per true object (name, else index): the frame and error vectors of its last match.
  struct LastError {
    std::uint64_t frame = 0;
    std::array<Vec3, 2> error{};
  };
  std::map<std::string, LastError> last_error_;
  bool waiting_ = false;
  std::uint64_t change_frame_ = 0;
  double change_stamp_ = 0.0;
};

/// Grasp errors of the found objects binned by their distance from the camera,
/// bins of `width` metres from 0, in distance order (empty bins left out).
struct DistanceBin {
  double lo = 0;                ///< the bin covers [lo, lo + width)
  std::vector<double> errors;   ///< grasp errors (mm)
};
std::vector<DistanceBin> by_distance(const EvalReport& report, double width);

/// Machine-readable report: every figure plus the raw per-object samples' stats.
std::string to_json(const std::vector<EvalReport>& sequences, const EvalReport& total,
                    const EvalOptions& options);
/// Human-readable report (GitHub Markdown tables).
std::string to_markdown(const std::vector<EvalReport>& sequences, const EvalReport& total,
                        const EvalOptions& options);
/// A few lines for the console.
std::string summary(const EvalReport& r);

}  // namespace graspflow::eval
