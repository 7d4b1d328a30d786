// The mode gate's switching policy (README, "Switching"): hold, confirm,
// margin, dwell, per-mode settings, the raw decision beside the decided one,
// frame order under load, and the errors of its settings.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "support/graph_harness.h"

namespace graspflow::test {
namespace {

using ::testing::HasSubstr;
using V = std::vector<std::string>;

std::string list(const std::vector<double>& values) {
  std::string out = "[";
  for (std::size_t i = 0; i < values.size(); ++i) out += (i ? ", " : "") + std::to_string(values[i]);
  return out + "]";
}

// Frames at 10 Hz (stamp = frame / 10) carrying `values` into a gate with
// `gate_params` and the `modes` entries given (YAML, indented 6).
std::string gate_graph(const std::vector<double>& values, const std::string& gate_params,
                       const std::string& modes,
                       const std::string& execution = "{max_in_flight: 4, threads: 2}") {
  return "execution: " + execution + R"(
nodes:
  - {id: source, type: scalar_source, params: {frame_hz: 10, values: )" +
         list(values) + R"(}}
  - id: gate
    type: mode_gate
    inputs: {value: source/value}
    params: )" + gate_params + R"(
    modes:
)" + modes;
}

// The modes `high` (value >= 0.5, a branch that doubles it) and `low`
// (value < -0.5).
std::string band_graph(const std::vector<double>& values, const std::string& gate_params,
                       const std::string& high_extra = "", const std::string& execution =
                                                               "{max_in_flight: 4, threads: 2}") {
  return gate_graph(values, gate_params, R"(      high: {rule: scalar_band, params: {min: 0.5}, subgraph: modules/double.yaml,
             inputs: {value: source/value})" + high_extra + R"(}
      low:  {rule: scalar_band, params: {max: -0.5}}
)", execution);
}

// Two overlapping bands on one value: a = [0, 10), b = [5, 20), softness 1,
// so in the overlap both apply and the confidences cross near 7.5
// (v = 6: a 0.982, b 0.632; v = 8: a 0.865, b 0.950; v = 9: a 0.632, b 0.982).
std::string overlap_graph(const std::vector<double>& values, const std::string& gate_params) {
  return gate_graph(values, gate_params, R"(      a: {rule: scalar_band, params: {min: 0, max: 10, softness: 1}}
      b: {rule: scalar_band, params: {min: 5, max: 20, softness: 1}}
)");
}

V raw_modes(const RunResult& r) {
  V out;
  for (const auto& rec : r.records) out.push_back(rec.raw_mode);
  return out;
}

TEST(Switching, WithoutAPolicyTheDecisionIsTheRawOne) {
  const auto r = run_graph(band_graph({1, 0, -1, 1, 0, 0, -1}, "{}"));
  const V expected{"high", "none", "low", "high", "none", "none", "low"};
  EXPECT_EQ(r.modes(), expected);
  EXPECT_EQ(raw_modes(r), expected);
  EXPECT_DOUBLE_EQ(r.records[0].raw_confidence, r.records[0].confidence);
}

TEST(Switching, HoldBridgesADropoutThenFallsToNone) {
  // 10 Hz, hold 0.25 s: two frames without the rule are held (0.1, 0.2 s
  // after it last applied), the third (0.3 s) is 'none'.
  const auto r = run_graph(band_graph({1, 0, 0, 1, 0, 0, 0, 0, 1}, "{hold_s: 0.25}"),
                           {"high/result"});
  EXPECT_EQ(r.modes(), (V{"high", "high", "high", "high", "high", "high", "none", "none", "high"}));
  EXPECT_EQ(raw_modes(r),
            (V{"high", "none", "none", "high", "none", "none", "none", "none", "high"}));
  // A held frame has no evidence of its mode: no branch runs, and says so.
  EXPECT_EQ(r.records[1].outcome, Outcome::kGated);
  EXPECT_DOUBLE_EQ(r.records[1].confidence, 0.0);
  EXPECT_FALSE(r.values.at("high/result")[1].has_value());
  EXPECT_EQ(r.records[3].outcome, Outcome::kProcessed);
  EXPECT_DOUBLE_EQ(*r.values.at("high/result")[3], 2.0);
}

// band_graph's modes as blind_band rules (tests/support/test_nodes.h): a
// value of 1000 is a frame the sensor saw nothing in, which no rule judges.
std::string blind_graph(const std::vector<double>& values, const std::string& gate_params) {
  return gate_graph(values, gate_params, R"(      high: {rule: blind_band, params: {min: 0.5, blind_from: 100}, subgraph: modules/double.yaml,
             inputs: {value: source/value}}
      low:  {rule: blind_band, params: {max: -0.5, blind_from: 100}}
)");
}

TEST(Switching, BlindFramesKeepTheModeForBlindHold) {
  // 10 Hz, hold 0.15 s, blind hold 0.45 s: four blind frames (B) are held
  // (0.1-0.4 s after high last applied), the fifth (0.5 s) is 'none'. A judged
  // frame where no mode applies (0) still ends at hold_s: frame 7 (0.1 s) is
  // held, frame 8 (0.2 s) is not, and the blind frame after it stays 'none'.
  const double B = 1000;
  const std::vector<double> v{1, B, B, B, B, B, 1, 0, 0, B};
  const auto r = run_graph(blind_graph(v, "{hold_s: 0.15, blind_hold_s: 0.45}"), {"high/result"});
  EXPECT_EQ(r.modes(), (V{"high", "high", "high", "high", "high", "none", "high", "high", "none",
                          "none"}));
  EXPECT_EQ(raw_modes(r), (V{"high", "none", "none", "none", "none", "none", "high", "none",
                             "none", "none"}));
  // A blind frame is no evidence for the branch either: no branch runs.
  EXPECT_EQ(r.records[2].outcome, Outcome::kGated);
  EXPECT_FALSE(r.values.at("high/result")[2].has_value());
  EXPECT_DOUBLE_EQ(*r.values.at("high/result")[6], 2.0);
  // Without blind_hold_s a blind frame is any frame without a mode: hold_s.
  EXPECT_EQ(run_graph(blind_graph(v, "{hold_s: 0.15}")).modes(),
            (V{"high", "high", "none", "none", "none", "none", "high", "high", "none", "none"}));
  // A frame only one rule cannot judge is not blind (low judges 0: not low).
  const auto judged = run_graph(blind_graph({1, 0, 0, 0}, "{blind_hold_s: 1.0}"));
  EXPECT_EQ(judged.modes(), (V{"high", "none", "none", "none"}));
  // Blind frames never keep a mode against another that applies.
  EXPECT_EQ(run_graph(blind_graph({1, B, -1, B}, "{blind_hold_s: 1.0}")).modes(),
            (V{"high", "high", "low", "low"}));
}

// The mode `high` as an approach_band rule (tests/support/test_nodes.h): the
// value is the distance of the thing the hand reaches for, seen from the near
// limit 0.15 m to 1 m; `low` (value < 0.15) is what the camera reads once
// that thing is inside the near limit (a counter beyond a pot's handle).
std::string approach_graph(const std::vector<double>& values, const std::string& high_rule) {
  return gate_graph(values, "{hold_s: 0.05, blind_hold_s: 0.35}", "      high: " + high_rule + R"(
      low:  {rule: scalar_band, params: {max: 0.15}}
)");
}

TEST(Switching, EvidenceGoneInsideTheNearLimitIsHeldAgainstARival) {
  // 10 Hz, coming nearer at 1 m/s: at 0.2 m the margin is 5 cm, so 0.1 s
  // later the target is inside the near limit. Those frames are no evidence
  // against `high`: it is kept for blind_hold_s (0.35 s after it last
  // applied: three frames), then `low` takes over.
  const std::vector<double> v{0.5, 0.4, 0.3, 0.2, 0.1, 0.1, 0.1, 0.1, 0.1};
  const std::string approach = "{rule: approach_band, params: {near: 0.15, far: 1.0}}";
  const auto r = run_graph(approach_graph(v, approach));
  EXPECT_EQ(r.modes(), (V{"high", "high", "high", "high", "high", "high", "high", "low", "low"}));
  EXPECT_EQ(raw_modes(r), (V{"high", "high", "high", "high", "low", "low", "low", "low", "low"}));
  // A held frame has no evidence of its mode: confidence 0, no branch.
  EXPECT_DOUBLE_EQ(r.records[4].confidence, 0.0);
  // A rule that says nothing of its evidence's clearance: the rival at once.
  const std::string plain = "{rule: scalar_band, params: {min: 0.15, max: 1.0}}";
  EXPECT_EQ(run_graph(approach_graph(v, plain)).modes(),
            (V{"high", "high", "high", "high", "low", "low", "low", "low", "low"}));
  // Still at the near limit (not coming nearer): the loss is not the
  // approach's, and the rival takes over at once.
  EXPECT_EQ(run_graph(approach_graph({0.15, 0.15, 0.15, 0.1, 0.1}, approach)).modes(),
            (V{"high", "high", "high", "low", "low"}));
  // Coming nearer but far from the limit (55 cm of margin) when lost.
  EXPECT_EQ(run_graph(approach_graph({0.9, 0.8, 0.7, 0.1, 0.1}, approach)).modes(),
            (V{"high", "high", "high", "low", "low"}));
  // Going away from it.
  EXPECT_EQ(run_graph(approach_graph({0.2, 0.3, 0.4, 0.1, 0.1}, approach)).modes(),
            (V{"high", "high", "high", "low", "low"}));
  // Hidden, with no rival: as a blind frame, blind_hold_s, then 'none'.
  EXPECT_EQ(run_graph(approach_graph({0.4, 0.3, 0.2, 5, 5, 5, 5, 5}, approach)).modes(),
            (V{"high", "high", "high", "high", "high", "high", "none", "none"}));
}

TEST(Switching, ARivalThatAppliesTakesOverAtOnceDespiteTheHold) {
  // Hold bridges frames where no mode applies; it never keeps a mode whose
  // rule stopped applying against another mode's.
  const auto r = run_graph(band_graph({1, -1, -1, 1}, "{hold_s: 1.0}"));
  EXPECT_EQ(r.modes(), (V{"high", "low", "low", "high"}));
}

TEST(Switching, ConfirmFramesMakesAChallengerWinInARow) {
  // Overlapping bands, both apply: b must win twice in a row to replace a.
  // Leaving 'none' needs no confirmation.
  const auto r = run_graph(overlap_graph({6, 9, 6, 9, 9, 6, 9}, "{confirm_frames: 2}"));
  EXPECT_EQ(raw_modes(r), (V{"a", "b", "a", "b", "b", "a", "b"}));
  EXPECT_EQ(r.modes(), (V{"a", "a", "a", "a", "b", "b", "b"}));
  // A challenger that applies while the current mode does not still waits:
  // without a hold the current mode gives way to 'none', which the next raw
  // decision leaves at once.
  const auto d = run_graph(band_graph({1, -1, 1, -1, -1, 1}, "{confirm_frames: 2}"));
  EXPECT_EQ(d.modes(), (V{"high", "none", "high", "none", "low", "none"}));
}

TEST(Switching, MarginKeepsTheCurrentModeWhileItStillApplies) {
  // v = 8: b beats a by 0.085 < 0.2, a stays; v = 9: by 0.35, b takes over.
  const std::vector<double> v{3, 6, 8, 9, 8};
  EXPECT_EQ(run_graph(overlap_graph(v, "{}")).modes(), (V{"a", "a", "b", "b", "b"}));
  const auto r = run_graph(overlap_graph(v, "{switch_margin: 0.2}"));
  EXPECT_EQ(r.modes(), (V{"a", "a", "a", "b", "b"}));
  EXPECT_EQ(r.records[2].raw_mode, "b");
  EXPECT_NEAR(r.records[2].confidence, 1 - std::exp(-2.0), 1e-9);  // a's, this frame
}

TEST(Switching, StayConfidenceIsHysteresis) {
  // Enter at 0.9, stay down to 0.5: a at v = 3 (0.950) enters, v = 1 (0.632)
  // stays, v = 0.2 (0.181) leaves.
  const auto r = run_graph(
      overlap_graph({3, 1, 0.2, 1, 3}, "{min_confidence: 0.9, stay_confidence: 0.5}"));
  EXPECT_EQ(r.modes(), (V{"a", "a", "none", "none", "a"}));
}

TEST(Switching, DwellHoldsOffOtherModesForAMinimumTime) {
  // b wins the raw decision from frame 1 while a still applies; dwell 0.25 s
  // lets it in at frame 3 (0.3 s after a was entered).
  const auto r = run_graph(overlap_graph({6, 9, 9, 9, 9}, "{dwell_s: 0.25}"));
  EXPECT_EQ(raw_modes(r), (V{"a", "b", "b", "b", "b"}));
  EXPECT_EQ(r.modes(), (V{"a", "a", "a", "b", "b"}));
}

TEST(Switching, AModeEntryOverridesTheGatesSettings) {
  // Only high holds.
  const auto r = run_graph(band_graph({1, 0, -1, 0, 1}, "{}", ", switching: {hold_s: 0.15}"));
  EXPECT_EQ(r.modes(), (V{"high", "high", "low", "none", "high"}));
}

TEST(Switching, DecisionsAreInFrameOrderUnderLoad) {
  // A jittery parallel node feeds the gate; with 16 frames in flight on two
  // threads the decided modes must equal a run of one frame at a time.
  std::vector<double> v;
  for (int i = 0; i < 1500; ++i) v.push_back((i * 7919) % 13 < 6 ? 1.0 : ((i * 31) % 5 == 0 ? -1.0 : 0.0));
  auto graph = [&](const std::string& execution) {
    return "execution: " + execution + R"(
nodes:
  - {id: source, type: scalar_source, params: {frame_hz: 30, values: )" +
           list(v) + R"(}}
  - {id: busy, type: work, inputs: {in: source/value}, params: {micros: 0, jitter_micros: 60}}
  - id: gate
    type: mode_gate
    inputs: {value: busy/out}
    params: {hold_s: 0.07, confirm_frames: 2, dwell_s: 0.1}
    modes:
      high: {rule: scalar_band, params: {min: 0.5}}
      low:  {rule: scalar_band, params: {max: -0.5}}
)";
  };
  const auto serial = run_graph(graph("{max_in_flight: 1, threads: 1}"));
  const auto loaded = run_graph(graph("{max_in_flight: 16, threads: 2}"));
  ASSERT_EQ(serial.records.size(), v.size());
  EXPECT_EQ(loaded.modes(), serial.modes());
  EXPECT_NE(serial.modes(), raw_modes(serial));  // the policy did something
}

TEST(Switching, SettingsErrorsNameTheGateAndTheMode) {
  auto d = diagnostics_of(band_graph({1}, "{hold_s: fast}"));
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].node, "gate");
  EXPECT_THAT(d[0].message, HasSubstr("hold_s"));
  d = diagnostics_of(band_graph({1}, "{}", ", switching: {hold: 0.1}"));
  ASSERT_EQ(d.size(), 1u);
  EXPECT_THAT(d[0].message, HasSubstr("hold"));
  EXPECT_THAT(d[0].message, HasSubstr("hold_s"));  // the valid keys are listed
  d = diagnostics_of(band_graph({1}, "{}", ", switching: 0.1"));
  ASSERT_EQ(d.size(), 1u);
  EXPECT_THAT(d[0].message, HasSubstr("mode 'high': 'switching' must be a mapping"));
  d = diagnostics_of(band_graph({1}, "{confirm_frames: 0}"));
  ASSERT_EQ(d.size(), 1u);
  EXPECT_THAT(d[0].message, HasSubstr("confirm_frames"));
}

}  // namespace
}  // namespace graspflow::test
