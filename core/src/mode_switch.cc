#include "mode_switch.h"

#include <algorithm>

namespace graspflow::detail {

void SwitchParams::visit(ParamVisitor& v) {
  v.field("hold_s", hold_s,
          "keep the current mode this long (s) after its rule last applied, then 'none' (bridges "
          "dropouts; 0: leave at once)",
          Limits::range(0.0, 3600.0));
  v.field("blind_hold_s", blind_hold_s,
          "through blind frames (no rule could judge them: no valid depth, as inside the "
          "camera's minimum range at the end of a reach; or the current mode's evidence, coming "
          "closer, is now inside that range: no other mode takes over then), keep the current "
          "mode this long (s) after its rule last applied (the longer of this and hold_s)",
          Limits::range(0.0, 3600.0));
  v.field("dwell_s", dwell_s,
          "no other mode takes over before the current one has lasted this long (s)",
          Limits::range(0.0, 3600.0));
  v.field("switch_margin", switch_margin,
          "while the current mode still applies, a challenger must beat its confidence by this",
          Limits::range(0.0, 1.0));
  v.field("stay_confidence", stay_confidence,
          "the current mode applies while its confidence is at least this (hysteresis; below "
          "0: min_confidence)",
          Limits::range(-1.0, 1.0));
  v.field("confirm_frames", confirm_frames,
          "a challenger must be the raw decision this many frames in a row to take over from "
          "another mode (leaving 'none' is immediate)",
          Limits::range(1.0, 1000.0));
}

bool ModeSwitch::applies(int mode, const std::vector<std::optional<double>>& scores) const {
  const SwitchParams& p = params_[mode];
  const double stay = p.stay_confidence >= 0 ? p.stay_confidence : min_confidence_;
  return scores[mode].has_value() && *scores[mode] >= stay;
}

void ModeSwitch::enter(int mode, double stamp) {
  current_ = mode;
  entered_ = stamp;
  last_applied_ = stamp;
  challenger_ = -1;
  challenger_frames_ = 0;
  approach_.clear();
}

namespace {
constexpr double kApproachWindowS = 0.5;  ///< the evidence's rate is fitted over this much
}  // namespace

bool ModeSwitch::hidden_near(double stamp) const {
  if (approach_.size() < 2) return false;
  // Least-squares rate of the evidence's depth over the window (a frame's
  // depth moves with tremor and noise; the fit averages them).
  const double t0 = approach_.front().first;
  double n = 0, st = 0, sz = 0, stt = 0, stz = 0;
  for (const auto& [t, c] : approach_) {
    const double x = t - t0;
    n += 1, st += x, sz += c.depth, stt += x * x, stz += x * c.depth;
  }
  const double det = n * stt - st * st;
  if (det <= 1e-12) return false;
  const double rate = (n * stz - st * sz) / det;  // m/s; < 0: coming nearer
  if (rate >= 0) return false;
  const auto& [t_last, c_last] = approach_.back();
  return c_last.margin + rate * std::max(0.0, stamp - t_last) <= 0.0;
}

int ModeSwitch::update(double stamp, int raw, const std::vector<std::optional<double>>& scores,
                       bool blind, const std::vector<std::optional<Clearance>>& clearance) {
  if (raw >= 0 && raw != current_) {
    challenger_frames_ = raw == challenger_ ? challenger_frames_ + 1 : 1;
    challenger_ = raw;
  } else {
    challenger_ = -1;
    challenger_frames_ = 0;
  }
  const bool confirmed =
      challenger_ >= 0 && challenger_frames_ >= params_[challenger_].confirm_frames;
  if (current_ < 0) {  // leaving 'none' needs no confirmation (hold_s bridges dropouts)
    if (challenger_ >= 0) enter(challenger_, stamp);
    return current_;
  }
  const SwitchParams& p = params_[current_];
  const bool applies_now = applies(current_, scores);
  if (applies_now) {
    last_applied_ = stamp;
    const std::size_t m = static_cast<std::size_t>(current_);
    if (m < clearance.size() && clearance[m]) {
      approach_.emplace_back(stamp, *clearance[m]);
      std::erase_if(approach_, [&](const auto& s) { return s.first < stamp - kApproachWindowS; });
    } else {
      approach_.clear();
    }
  }
  // The current mode's evidence went out of sight by coming inside the near
  // limit: this frame is no evidence against it (as a blind frame), and no
  // other mode takes over while the blind hold lasts.
  const bool hidden = !applies_now && hidden_near(stamp);
  const bool no_evidence = blind || hidden;
  const double since = std::max(0.0, stamp - last_applied_);
  const bool held_hidden = hidden && since < std::max(p.hold_s, p.blind_hold_s);
  const double in_mode = std::max(0.0, stamp - entered_);
  if (confirmed && !held_hidden && in_mode >= p.dwell_s &&
      (!applies_now || *scores[challenger_] >= *scores[current_] + p.switch_margin)) {
    enter(challenger_, stamp);
  } else if (!applies_now &&
             since >= (no_evidence ? std::max(p.hold_s, p.blind_hold_s) : p.hold_s)) {
    // The hold ran out: 'none', unless a confirmed challenger only waited for
    // the dwell, which no longer binds.
    current_ = -1;
    if (confirmed) enter(challenger_, stamp);
  }
  return current_;
}

}  // namespace graspflow::detail
