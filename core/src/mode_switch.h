// The mode gate's switching policy: what turns each frame's raw decision (the
// applicable mode with the highest confidence) into a decision that does not
// flicker. It keeps the current mode through short dropouts (hold), makes a
// challenger win for some frames in a row (confirm) and by a margin while the
// current mode still applies (switch_margin, stay_confidence: hysteresis on
// confidence), and lets no other mode take over before a minimum time in the
// current one (dwell), and keeps it longer through frames that hold no
// evidence either way (blind_hold: no valid depth, or the current mode's
// evidence gone inside the camera's near limit as it came closer). Times are in seconds of
// the frames' stamps, so a policy means the same at 15 and at 60 fps. Every setting at its default gives the
// raw decision unchanged.
#pragma once

#include <optional>
#include <utility>
#include <vector>

#include "graspflow/mode.h"
#include "graspflow/params.h"

namespace graspflow::detail {

/// One mode's switching settings (the gate's `params`, overridden per mode by
/// its entry's `switching:`).
struct SwitchParams {
  double hold_s = 0.0;
  double blind_hold_s = 0.0;
  double dwell_s = 0.0;
  double switch_margin = 0.0;
  double stay_confidence = -1.0;  ///< < 0: the gate's min_confidence
  int confirm_frames = 1;

  void visit(ParamVisitor& v);
  /// Whether any setting differs from the raw decision's.
  bool active() const {
    return hold_s > 0 || blind_hold_s > 0 || dwell_s > 0 || switch_margin > 0 ||
           stay_confidence >= 0 || confirm_frames > 1;
  }
};

/// The switching state of one run; fed every frame, in frame order.
class ModeSwitch {
 public:
  ModeSwitch(std::vector<SwitchParams> per_mode, double min_confidence)
      : params_(std::move(per_mode)), min_confidence_(min_confidence) {}

  /// `raw`: this frame's raw decision (-1: none); `scores[i]`: mode i's
  /// confidence, nullopt when its rule did not apply (or was not consulted);
  /// `blind`: no rule could judge the frame (GateNode::Scores::blind);
  /// `clearance[i]`: how near mode i's evidence comes to the near limit,
  /// when its rule applied and says (ModeRule::clearance; empty: none does).
  /// Returns the decided mode (-1: none).
  int update(double stamp, int raw, const std::vector<std::optional<double>>& scores,
             bool blind, const std::vector<std::optional<Clearance>>& clearance = {});
  /// Whether the current mode's evidence, coming nearer at the rate its depth
  /// did over its last half second of frames, would at `stamp` reach the near
  /// limit (its last margin, less the distance come since, at most 0).
  bool hidden_near(double stamp) const;

  int current() const { return current_; }

 private:
  void enter(int mode, double stamp);
  bool applies(int mode, const std::vector<std::optional<double>>& scores) const;

  std::vector<SwitchParams> params_;
  double min_confidence_;
  int current_ = -1;
  double entered_ = 0.0;       ///< stamp the current mode was entered at
  double last_applied_ = 0.0;  ///< last stamp the current mode's rule applied
  int challenger_ = -1;        ///< the raw decision when it differs from current_
  int challenger_frames_ = 0;  ///< frames in a row it has been
  /// (stamp, clearance) of the current mode's evidence on the frames its rule
  /// applied, the last half second of them.
  std::vector<std::pair<double, Clearance>> approach_;
};

}  // namespace graspflow::detail
