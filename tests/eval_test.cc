// The evaluation: statistics, the evaluator on frames with known answers, suite
// files and their errors, `graspflow eval`, and the graph-level regression
// suite (configs/eval/regression.yaml) against its floors and golden figures.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "support/temp_path.h"
#include "eval/evaluation.h"
#include "eval/noise.h"
#include "eval/plot.h"
#include "eval/suite.h"
#include "sim/record.h"
#include "io/data_path.h"
#include "support/command.h"

namespace graspflow::test {
namespace {

namespace fs = std::filesystem;
using eval::EvalReport;
using eval::Evaluator;
using eval::Stats;

TEST(EvalStats, MedianP95MaxOfKnownSamples) {
  std::vector<double> v;
  for (int i = 1; i <= 101; ++i) v.push_back(i);  // 1..101
  const Stats s = Stats::of(v);
  EXPECT_EQ(s.n, 101u);
  EXPECT_DOUBLE_EQ(s.median, 51);
  EXPECT_DOUBLE_EQ(s.p95, 96);
  EXPECT_DOUBLE_EQ(s.max, 101);
  EXPECT_EQ(Stats::of({}).n, 0u);
  EXPECT_DOUBLE_EQ(Stats::of({4, 2}).median, 3);
}

FrameRecord frame(std::uint64_t i, const std::string& mode) {
  FrameRecord f;
  f.frame = i;
  f.stamp = 0.1 * static_cast<double>(i);
  f.mode = mode;
  f.latency_ms = 1.0;
  return f;
}

// A detection that is only a centre (what object matching looks at).
DetectedObject det(const Vec3& centroid) {
  DetectedObject o;
  o.centroid = centroid;
  return o;
}

TEST(Evaluator, ConfusionRecallGraspAndWidthErrorsAndDelay) {
  Evaluator ev("synthetic");
  GroundTruth truth;
  truth.mode = "tabletop";
  GroundTruthObject g;
  g.centroid = {0, 0, 0.5};
  g.grasp = {Vec3{-0.02, 0, 0.5}, Vec3{0.02, 0, 0.5}};  // 4 cm wide
  truth.objects = {g};
  Objects est;
  DetectedObject o;
  o.centroid = {0.003, 0, 0.5};
  o.grasp = {Vec3{0.025, 0, 0.5}, Vec3{-0.018, 0, 0.5}};  // pairs swapped; 4.3 cm wide
  est.objects = {o};
  // Frames 0, 1: wrong mode (delay 2 frames = 0.2 s), then 3 right frames, the
  // last one without the object found (an estimate 10 cm off).
  ev.add(frame(0, "none"), nullptr, &truth);
  ev.add(frame(1, "doorknob"), nullptr, &truth);
  ev.add(frame(2, "tabletop"), &est, &truth);
  ev.add(frame(3, "tabletop"), &est, &truth);
  Objects far = est;
  far.objects[0].centroid = {0.1, 0, 0.5};
  ev.add(frame(4, "tabletop"), &far, &truth);
  // The true mode changes to doorknob and is never estimated.
  GroundTruth door;
  door.mode = "doorknob";
  ev.add(frame(5, "tabletop"), nullptr, &door);
  const EvalReport r = ev.finish();
  EXPECT_EQ(r.frames, 6u);
  EXPECT_EQ(r.confusion.at("tabletop").at("tabletop"), 3u);
  EXPECT_EQ(r.confusion.at("tabletop").at("none"), 1u);
  EXPECT_EQ(r.confusion.at("doorknob").at("tabletop"), 1u);
  EXPECT_DOUBLE_EQ(r.accuracy("tabletop"), 0.6);
  EXPECT_DOUBLE_EQ(r.accuracy("doorknob"), 0.0);
  EXPECT_DOUBLE_EQ(r.accuracy("pot_handle"), -1);
  EXPECT_DOUBLE_EQ(r.overall_accuracy(), 0.5);
  EXPECT_EQ(r.truth_objects, 5u);
  EXPECT_EQ(r.found_objects, 2u);
  ASSERT_EQ(r.grasp_error_mm.size(), 2u);
  EXPECT_NEAR(r.grasp_error_mm[0], 5.0, 1e-9);  // worse point of the better pairing: 25 vs 20 mm
  EXPECT_NEAR(r.width_error_mm[0], 3.0, 1e-9);
  EXPECT_NEAR(r.distance_m[0], 0.5, 1e-12);
  ASSERT_EQ(r.delay_frames.size(), 1u);
  EXPECT_DOUBLE_EQ(r.delay_frames[0], 2);
  EXPECT_NEAR(r.delay_ms[0], 200, 1e-9);
  EXPECT_EQ(r.never_decided, 1u);
  // Reports carry the same figures.
  const auto j = nlohmann::json::parse(eval::to_json({r}, r, {}));
  EXPECT_DOUBLE_EQ(j["total"]["accuracy"]["tabletop"].get<double>(), 0.6);
  EXPECT_EQ(j["sequences"][0]["objects"]["found"].get<int>(), 2);
  const std::string md = eval::to_markdown({r}, r, {});
  EXPECT_NE(md.find("| tabletop | 1 | 1 | 3 | 60.0 % |"), std::string::npos) << md;
}

TEST(Evaluator, SwitchesAndFlickerOfTheDecidedAndTheRawMode) {
  // Truth: tabletop for 6 frames, then doorknob for 3. Decided: none,
  // tabletop x5 (one switch, right), doorknob x3 (right): no flicker. Raw:
  // tabletop, none, tabletop, doorknob, tabletop, tabletop, doorknob, none,
  // doorknob: switches into none (frame 1), doorknob (3, truth tabletop) and
  // none (7) are spurious; the switches back to the truth are not.
  Evaluator ev("switching");
  GroundTruth table, door;
  table.mode = "tabletop";
  door.mode = "doorknob";
  const std::vector<std::string> decided{"none",     "tabletop", "tabletop", "tabletop", "tabletop",
                                         "tabletop", "doorknob", "doorknob", "doorknob"};
  const std::vector<std::string> raw{"tabletop", "none",     "tabletop", "doorknob", "tabletop",
                                     "tabletop", "doorknob", "none",     "doorknob"};
  for (std::size_t i = 0; i < decided.size(); ++i) {
    FrameRecord f = frame(i, decided[i]);
    f.raw_mode = raw[i];
    ev.add(f, nullptr, i < 6 ? &table : &door);
  }
  const EvalReport r = ev.finish();
  EXPECT_EQ(r.switches, 2u);
  EXPECT_EQ(r.spurious_switches, 0u);
  EXPECT_EQ(r.raw_switches, 8u);
  EXPECT_EQ(r.raw_spurious_switches, 3u);
  EXPECT_NEAR(r.raw_accuracy(), 6.0 / 9.0, 1e-12);
  EXPECT_NEAR(r.overall_accuracy(), 8.0 / 9.0, 1e-12);
  const auto j = nlohmann::json::parse(eval::to_json({r}, r, {}));
  EXPECT_EQ(j["total"]["switches"]["raw_spurious"].get<int>(), 3);
  EXPECT_EQ(j["total"]["switches"]["spurious"].get<int>(), 0);
}

// Precision: the share of detections (on frames with ground truth) matched to
// a true object, one to one. A second fragment of the same object, or a
// detection where there is nothing, is a false detection.
TEST(Evaluator, PrecisionMatchesDetectionsToTrueObjectsOneToOne) {
  Evaluator ev("precision");
  GroundTruth truth;
  truth.mode = "tabletop";
  GroundTruthObject a, b;
  a.centroid = {0, 0, 0.5};
  b.centroid = {0.2, 0, 0.5};
  truth.objects = {a, b};
  Objects est;
  // Two fragments near a (the nearer one matches), one near b, one on nothing.
  est.objects = {det({0.03, 0, 0.5}), det({0.01, 0, 0.5}), det({0.2, 0.02, 0.5}), det({-0.3, 0, 0.5})};
  ev.add(frame(0, "tabletop"), &est, &truth);
  // A frame with no object in view: its detection is false; a frame without
  // ground truth counts for nothing.
  GroundTruth empty;
  empty.mode = "tabletop";
  Objects one;
  one.objects = {det({0, 0, 0.4})};
  ev.add(frame(1, "tabletop"), &one, &empty);
  ev.add(frame(2, "tabletop"), &one, nullptr);
  const EvalReport r = ev.finish();
  EXPECT_EQ(r.truth_objects, 2u);
  EXPECT_EQ(r.found_objects, 2u);
  EXPECT_EQ(r.detections, 5u);
  EXPECT_EQ(r.true_detections(), 2u);
  EXPECT_DOUBLE_EQ(r.precision(), 0.4);
  EXPECT_DOUBLE_EQ(r.recall(), 1.0);
  ASSERT_EQ(r.grasp_error_mm.size(), 2u);
  const auto j = nlohmann::json::parse(eval::to_json({r}, r, {}));
  EXPECT_DOUBLE_EQ(j["total"]["objects"]["precision"].get<double>(), 0.4);
  EXPECT_EQ(j["total"]["objects"]["detections"].get<int>(), 5);
  EXPECT_NE(eval::summary(r).find("precision 40.0 %"), std::string::npos) << eval::summary(r);
  // Merged reports pool the counts; an expectation on precision is checked.
  EvalReport total = r;
  total.merge(r);
  EXPECT_EQ(total.detections, 10u);
  eval::Expectation e;
  e.precision = 0.5;
  ASSERT_EQ(eval::check(r, e).size(), 1u);
  EXPECT_NE(eval::check(r, e)[0].find("object precision 0.400 < 0.500"), std::string::npos);
  EXPECT_DOUBLE_EQ(Evaluator("none").finish().precision(), -1);
}

// A detection on a real thing the truth does not grade (a clutter box, a
// tray, a key) is a true detection that finds nothing: it raises the
// precision, not the recall. One per thing; a second fragment of it, or a
// detection just outside its box (beyond the margin), is false.
TEST(Evaluator, DetectionsOnUngradedThingsAreTrueButFindNothing) {
  Evaluator ev("others");
  GroundTruth truth;
  truth.mode = "tabletop";
  GroundTruthObject eraser;
  eraser.centroid = {0, 0, 0.5};
  truth.objects = {eraser};
  // An 8 x 8 x 10 cm box whose axes are turned 45 deg about the camera's z.
  GroundTruthOther box;
  box.center = {0.3, 0, 0.5};
  const double c = std::sqrt(0.5);
  box.axes = {{{c, c, 0}, {-c, c, 0}, {0, 0, 1}}};
  box.half = {0.04, 0.04, 0.05};
  truth.others = {box};
  Objects est;
  // The eraser; two fragments in the box (the nearer one to its centre
  // counts); one 0.04 + 0.008 along the box's first axis (inside the 1 cm
  // margin), on the second frame; one at the box's corner direction but
  // 0.04 + 0.02 out (outside).
  est.objects = {det({0.01, 0, 0.5}), det({0.3 + 0.02, 0, 0.5}), det({0.3, 0.005, 0.5})};
  ev.add(frame(0, "tabletop"), &est, &truth);
  Objects edge;
  edge.objects = {det({0.3 + 0.048 * c, 0.048 * c, 0.5})};
  ev.add(frame(1, "tabletop"), &edge, &truth);
  Objects out;
  out.objects = {det({0.3 + 0.06 * c, 0.06 * c, 0.5})};
  ev.add(frame(2, "tabletop"), &out, &truth);
  const EvalReport r = ev.finish();
  EXPECT_EQ(r.truth_objects, 3u);
  EXPECT_EQ(r.found_objects, 1u);
  EXPECT_EQ(r.detections, 5u);
  EXPECT_EQ(r.on_others, 2u);
  EXPECT_EQ(r.true_detections(), 3u);
  EXPECT_DOUBLE_EQ(r.precision(), 0.6);
  EXPECT_DOUBLE_EQ(r.recall(), 1.0 / 3.0);
  ASSERT_EQ(r.grasp_error_mm.size(), 1u);  // nothing graded on the box
  const auto j = nlohmann::json::parse(eval::to_json({r}, r, {}));
  EXPECT_EQ(j["total"]["objects"]["on_ungraded"].get<int>(), 2);
  EXPECT_DOUBLE_EQ(j["other_margin_m"].get<double>(), 0.01);
  EvalReport total = r;
  total.merge(r);
  EXPECT_EQ(total.on_others, 4u);
}

// Objects are graded within EvalOptions::object_range of the camera (1 m by
// default, the paper's working range): a true object and a detection beyond
// it count neither way, and the target keeps pointing at its own detection
// when farther ones are set aside.
TEST(Evaluator, ObjectsBeyondTheGradedRangeCountNeitherWay) {
  GroundTruth truth;
  truth.mode = "tabletop";
  truth.target = "near";
  GroundTruthObject near, far;
  near.name = "near";
  near.centroid = {0.05, 0, 0.25};
  far.name = "far";
  far.centroid = {0.6, 0, 0.9};  // 1.08 m from the camera
  truth.objects = {near, far};
  Objects est;
  // The far object found, the near one found (and the target), one false
  // detection in range and one beyond it.
  est.objects = {det({0.6, 0, 0.9}), det({0.05, 0.01, 0.25}), det({-0.2, 0, 0.5}), det({0, 0, 1.5})};
  est.target = 1;
  Evaluator graded("graded");
  graded.add(frame(0, "tabletop"), &est, &truth);
  const EvalReport r = graded.finish();
  EXPECT_EQ(r.truth_objects, 1u);
  EXPECT_EQ(r.found_objects, 1u);
  EXPECT_EQ(r.detections, 2u);
  EXPECT_EQ(r.truth_beyond_range, 1u);
  EXPECT_EQ(r.detections_beyond_range, 2u);
  EXPECT_DOUBLE_EQ(r.precision(), 0.5);
  EXPECT_EQ(r.intent_frames, 1u);
  EXPECT_EQ(r.intent_right, 1u);  // the target's index followed its detection
  ASSERT_EQ(r.distance_m.size(), 1u);
  const auto j = nlohmann::json::parse(eval::to_json({r}, r, {}));
  EXPECT_EQ(j["total"]["objects"]["truth_beyond_range"].get<int>(), 1);
  EXPECT_EQ(j["total"]["objects"]["detections_beyond_range"].get<int>(), 2);
  EXPECT_DOUBLE_EQ(j["object_range_m"].get<double>(), 1.0);
  // object_range 0 grades everything.
  eval::EvalOptions all;
  all.object_range = 0;
  Evaluator every("all", all);
  every.add(frame(0, "tabletop"), &est, &truth);
  const EvalReport a = every.finish();
  EXPECT_EQ(a.truth_objects, 2u);
  EXPECT_EQ(a.found_objects, 2u);
  EXPECT_EQ(a.detections, 4u);
  EXPECT_EQ(a.truth_beyond_range + a.detections_beyond_range, 0u);
  EvalReport total = r;
  total.merge(r);
  EXPECT_EQ(total.detections_beyond_range, 4u);
}

// Intent: frames whose ground truth names the target and puts it within
// 30 cm score whether the estimate's target is the detection matched to it;
// a frame without a target, or with the other object as target, is wrong.
TEST(Evaluator, IntentScoresTheTargetWithinThirtyCentimetres) {
  Evaluator ev("intent");
  auto truth_at = [](double z) {
    GroundTruth t;
    t.mode = "tabletop";
    t.target = "taken";
    GroundTruthObject passed, taken;
    passed.name = "passed";
    passed.centroid = {-0.1, 0, z};
    taken.name = "taken";
    taken.centroid = {0.1, 0, z};
    t.objects = {passed, taken};
    return t;
  };
  auto estimate = [](double z, int target) {
    Objects o;
    DetectedObject a, b;
    a.centroid = {-0.1, 0, z};
    b.centroid = {0.1, 0, z};
    o.objects = {a, b};
    o.target = target;
    return o;
  };
  const GroundTruth far = truth_at(0.5), near = truth_at(0.25);
  const Objects far_wrong = estimate(0.5, 0), right = estimate(0.25, 1), wrong = estimate(0.25, 0),
                none = estimate(0.25, -1);
  ev.add(frame(0, "tabletop"), &far_wrong, &far);  // 51 cm away: not scored
  ev.add(frame(1, "tabletop"), &right, &near);
  ev.add(frame(2, "tabletop"), &right, &near);
  ev.add(frame(3, "tabletop"), &wrong, &near);
  ev.add(frame(4, "tabletop"), &none, &near);
  ev.add(frame(5, "tabletop"), nullptr, &near);  // the branch did not run
  const EvalReport r = ev.finish();
  EXPECT_EQ(r.intent_frames, 5u);
  EXPECT_EQ(r.intent_right, 2u);
  EXPECT_DOUBLE_EQ(r.intent(), 0.4);
  const auto j = nlohmann::json::parse(eval::to_json({r}, r, {}));
  EXPECT_EQ(j["total"]["intent"]["frames"].get<int>(), 5);
  EXPECT_DOUBLE_EQ(j["total"]["intent"]["accuracy"].get<double>(), 0.4);
  EXPECT_NE(eval::summary(r).find("intent 40.0 % of 5 frames"), std::string::npos) << eval::summary(r);
  eval::Expectation e;
  e.intent = 0.95;
  ASSERT_EQ(eval::check(r, e).size(), 1u);
  EXPECT_NE(eval::check(r, e)[0].find("intent 0.400 < 0.950 (5 frames)"), std::string::npos);
  // No target named: nothing scored, nothing reported.
  Evaluator plain("plain");
  GroundTruth untargeted = near;
  untargeted.target.clear();
  plain.add(frame(0, "tabletop"), &right, &untargeted);
  EXPECT_DOUBLE_EQ(plain.finish().intent(), -1);
}

fs::path write_suite(const std::string& name, const std::string& text) {
  const fs::path p = temp_path("graspflow_suite_" + name + ".yaml");
  std::ofstream(p) << text;
  return p;
}

std::string load_error(const std::string& text) {
  try {
    eval::load_suite(write_suite("bad", text).string());
  } catch (const sources::ConfigError& e) {
    return e.what();
  }
  return "";
}

// A suite's cameras: each scene sequence without a camera of its own is
// recorded once per camera; a recording keeps its camera.yaml.
TEST(EvalSuite, CamerasMultiplyTheSceneSequences) {
  const std::string scenes = GRASPFLOW_SOURCE_DIR "/configs/scenes/";
  const std::string cams = GRASPFLOW_SOURCE_DIR "/configs/cameras/";
  const std::string rec = GRASPFLOW_SOURCE_DIR "/tests/data/tum_table3";
  const auto p = write_suite("cams", "graph: g.yaml\ncameras: [" + cams + "kinect_v1.yaml, " + cams +
                                         "phone_lidar.yaml]\nsequences:\n"
                                         "  - {name: knob, scene: " + scenes + "door_knob.yaml}\n"
                                         "  - {name: own, scene: " + scenes + "door_knob.yaml, camera: " + cams +
                                         "realsense_d435.yaml}\n"
                                         "  - {input: " + rec + "}\n");
  const eval::Suite s = eval::load_suite(p.string());
  ASSERT_EQ(s.sequences.size(), 4u);
  EXPECT_EQ(s.sequences[0].name, "knob @ kinect_v1");
  EXPECT_EQ(s.sequences[0].camera, cams + "kinect_v1.yaml");
  EXPECT_EQ(s.sequences[1].name, "knob @ phone_lidar");
  EXPECT_EQ(s.sequences[2].name, "own");
  EXPECT_EQ(s.sequences[2].camera, cams + "realsense_d435.yaml");
  EXPECT_EQ(s.sequences[3].name, "tum_table3");
  EXPECT_TRUE(s.sequences[3].camera.empty());
  EXPECT_NE(load_error("graph: g.yaml\ncameras: [nowhere.yaml]\nsequences:\n  - {scene: " + scenes +
                       "door_knob.yaml}\n").find(":2:10: no camera file"),
            std::string::npos);
  EXPECT_NE(load_error("graph: g.yaml\nsequences:\n  - {input: " + rec + ", camera: " + cams + "kinect_v1.yaml}\n")
                .find("a recording has its own camera.yaml"),
            std::string::npos);
}

TEST(EvalSuite, ReadsSequencesAndRejectsBadFilesByPlace) {
  const std::string scenes = GRASPFLOW_SOURCE_DIR "/configs/scenes/";
  const auto ok = write_suite("ok", "graph: g.yaml\nseed: 4\nsequences:\n"
                                    "  - {scene: " + scenes + "door_knob.yaml, every: 3, "
                                    "expect: {accuracy: 0.9}, set: [a.b=1]}\n");
  const eval::Suite s = eval::load_suite(ok.string());
  ASSERT_EQ(s.sequences.size(), 1u);
  EXPECT_EQ(s.sequences[0].name, "door_knob");
  EXPECT_EQ(s.sequences[0].seed, 4u);
  EXPECT_EQ(s.sequences[0].every, 3);
  EXPECT_EQ(s.sequences[0].sets, std::vector<std::string>{"a.b=1"});
  EXPECT_DOUBLE_EQ(*s.sequences[0].expect.accuracy, 0.9);
  EXPECT_EQ(s.graph, (ok.parent_path() / "g.yaml").string());

  EXPECT_NE(load_error("graph: g.yaml\nsequences:\n  - {scene: nowhere.yaml}\n").find(":3:13: no scene file"),
            std::string::npos);
  // A name the file system cannot look at: the same error, with the reason.
  const std::string too_long = load_error("graph: g.yaml\nsequences:\n  - {scene: " + std::string(400, 'R') + "}\n");
  EXPECT_NE(too_long.find(":3:13: no scene file"), std::string::npos) << too_long;
  EXPECT_NE(too_long.find("File name too long"), std::string::npos) << too_long;
  EXPECT_NE(load_error("graph: g.yaml\nsequencs: []\n").find(":2:1: unknown key 'sequencs'"),
            std::string::npos);
  EXPECT_NE(load_error("graph: g.yaml\nsequences:\n  - {scene: " + scenes +
                       "door_knob.yaml, every: many}\n").find("key 'every' expects int, got 'many'"),
            std::string::npos);
  EXPECT_NE(load_error("graph: g.yaml\nsequences: [\n").find("YAML syntax error"), std::string::npos);
  EXPECT_NE(load_error("sequences: []\n").find("'graph' is required"), std::string::npos);

  // A recording instead of a scene: evaluated as it is (no recording step).
  const std::string rec = GRASPFLOW_SOURCE_DIR "/tests/data/tum_table3";
  const auto in = write_suite("input", "graph: g.yaml\nsequences:\n  - {input: " + rec +
                                           ", expect: {precision: 0.8}}\n");
  const eval::Suite si = eval::load_suite(in.string());
  ASSERT_EQ(si.sequences.size(), 1u);
  EXPECT_EQ(si.sequences[0].name, "tum_table3");
  EXPECT_EQ(si.sequences[0].input, rec);
  EXPECT_TRUE(si.sequences[0].scene.empty());
  EXPECT_DOUBLE_EQ(*si.sequences[0].expect.precision, 0.8);
  EXPECT_NE(load_error("graph: g.yaml\nsequences:\n  - {input: /nowhere}\n")
                .find(":3:13: no recording with ground truth at /nowhere"),
            std::string::npos);
  EXPECT_NE(load_error("graph: g.yaml\nsequences:\n  - {input: " + rec + ", scene: " + scenes + "door_knob.yaml}\n")
                .find("give 'scene' or 'input', not both"),
            std::string::npos);
  EXPECT_NE(load_error("graph: g.yaml\nsequences:\n  - {name: x}\n").find("needs a 'scene' to record or an 'input'"),
            std::string::npos);
}

TEST(EvalCli, RejectsBadUsageAndWritesReports) {
  const std::string cli = GRASPFLOW_CLI;
  EXPECT_EQ(run_command(cli + " eval graphs/paper.yaml").exit_code, 2);  // neither --input nor --suite
  const auto no_truth = run_command(cli + " eval " GRASPFLOW_SOURCE_DIR "/graphs/paper.yaml --input /tmp");
  EXPECT_EQ(no_truth.exit_code, 2);
  EXPECT_NE(no_truth.output.find("no groundtruth.jsonl"), std::string::npos) << no_truth.output;
  // A short recording, evaluated from the command line.
  const fs::path dir = temp_path("graspflow_eval_cli");
  fs::remove_all(dir);
  sources::RecordOptions rec;
  rec.scene = GRASPFLOW_SOURCE_DIR "/configs/scenes/door_lever.yaml";
  rec.out_dir = (dir / "lever").string();
  rec.every = 12;
  sources::record_sequence(rec);
  // Run from an empty working directory: the graph's own sinks (results to
  // out/paper.jsonl, overlays to out/overlay, relative paths) are left out,
  // so eval writes only its report.
  const fs::path cwd = dir / "cwd";
  fs::create_directories(cwd);
  const auto r = run_command("cd " + cwd.string() + " && " + cli + " eval " GRASPFLOW_SOURCE_DIR
                             "/graphs/paper.yaml --input " + rec.out_dir + " --report " +
                             (dir / "report").string() + " --set overlay.every=1000");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::is_empty(cwd)) << "eval wrote into its working directory";
  // A suite with a scene records it under a temporary --work, removed after.
  const fs::path suite = write_suite("cwd", "graph: " GRASPFLOW_SOURCE_DIR "/graphs/paper.yaml\nsequences:\n"
                                            "  - {scene: " GRASPFLOW_SOURCE_DIR "/configs/scenes/door_knob.yaml, "
                                            "frames: 2}\n");
  const auto rs = run_command("cd " + cwd.string() + " && " + cli + " eval --suite " + suite.string());
  ASSERT_EQ(rs.exit_code, 0) << rs.output;
  EXPECT_TRUE(fs::is_empty(cwd)) << "eval --suite wrote into its working directory";
  std::ifstream in(dir / "report" / "report.json");
  const auto j = nlohmann::json::parse(in);
  EXPECT_EQ(j["total"]["frames"].get<int>(), 10);
  EXPECT_DOUBLE_EQ(j["total"]["accuracy"]["doorknob"].get<double>(), 1.0);
  EXPECT_TRUE(fs::exists(dir / "report" / "report.md"));
  // A --report that is a file: refused before any sequence runs, the file kept.
  std::ofstream(dir / "a_file") << "kept";
  const auto onto_file = run_command(cli + " eval " GRASPFLOW_SOURCE_DIR "/graphs/paper.yaml --input " +
                                     rec.out_dir + " --report " + (dir / "a_file").string());
  EXPECT_EQ(onto_file.exit_code, 2) << onto_file.output;
  EXPECT_NE(onto_file.output.find("--report: folder"), std::string::npos) << onto_file.output;
  EXPECT_EQ(onto_file.output.find("frames/s"), std::string::npos) << "a sequence ran: " << onto_file.output;
  std::ifstream kept(dir / "a_file");
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(kept), {}), "kept");
}

TEST(EvalPlot, TicksAndAPolylinePerSeries) {
  EXPECT_EQ(eval::nice_ticks(0, 100, 4), (std::vector<double>{0, 25, 50, 75, 100}));
  const auto t = eval::nice_ticks(0.2, 0.9, 4);
  ASSERT_EQ(t.size(), 4u);
  for (std::size_t i = 0; i < t.size(); ++i) EXPECT_NEAR(t[i], 0.2 * static_cast<double>(i + 1), 1e-12);
  const std::string svg = eval::line_plot_svg(
      {"T <1>", "x", "y"}, {{"a", {{0, 1}, {1, 2}, {2, 3}}}, {"b", {{0, 0}, {2, 5}}}});
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  std::size_t polylines = 0, circles = 0;
  for (std::size_t at = 0; (at = svg.find("<polyline", at)) != std::string::npos; ++at) ++polylines;
  for (std::size_t at = 0; (at = svg.find("<circle", at)) != std::string::npos; ++at) ++circles;
  EXPECT_EQ(polylines, 2u);
  EXPECT_EQ(circles, 5u);
  EXPECT_NE(svg.find("T &lt;1&gt;"), std::string::npos);  // escaped title
}

TEST(EvalNoise, PlanarNoiseStdFollowsTheCameraModel) {
  // The paper's Figs. 8 and 9: 5 mm at 30 cm, 8 mm at 90 cm. The residuals of
  // a plane fit hold the model's Gaussian part plus its small wave error.
  sources::CameraModel cam;
  const auto noise = eval::planar_noise(cam, {0.3, 0.9}, 2, 5);
  ASSERT_EQ(noise.size(), 2u);
  EXPECT_NEAR(noise[0].std_mm, 5.0, 0.4);
  EXPECT_NEAR(noise[1].std_mm, 8.0, 0.6);
  EXPECT_NEAR(noise[0].mean_mm, 0.0, 0.1);
  EXPECT_GT(noise[0].points, 30000u);
  std::size_t in_histogram = 0;
  for (auto n : noise[0].histogram) in_histogram += n;
  EXPECT_GT(in_histogram, noise[0].points * 99 / 100);  // +-30 mm holds 6 sigma
}

TEST(EvalSuite, PlotsAndNoiseSectionsAreChecked) {
  const std::string scenes = GRASPFLOW_SOURCE_DIR "/configs/scenes/";
  const std::string head = "graph: g.yaml\nsequences:\n  - {name: a, scene: " + scenes + "door_knob.yaml}\n";
  EXPECT_NE(load_error(head + "plots:\n  - {name: p, kind: sweep, sequences: [b], x: [1]}\n")
                .find("no sequence named 'b'"),
            std::string::npos);
  EXPECT_NE(load_error(head + "plots:\n  - {name: p, kind: sweep, sequences: [a], x: [1, 2]}\n")
                .find("one value per sequence"),
            std::string::npos);
  EXPECT_NE(load_error(head + "plots:\n  - {name: p, kind: sweep, sequences: [a], x: [1], y: [speed]}\n")
                .find("unknown metric 'speed'"),
            std::string::npos);
  EXPECT_NE(load_error(head + "plots:\n  - {name: p, kind: pie}\n").find("'distance' or 'sweep'"),
            std::string::npos);
  EXPECT_NE(load_error(head + "noise: {camera: nowhere.yaml}\n").find("no camera file"), std::string::npos);
  const auto ok = write_suite("plots", head + "plots:\n  - {name: p, kind: sweep, sequences: [a], x: [3], "
                                              "y: [accuracy, recall]}\n");
  const eval::Suite s = eval::load_suite(ok.string());
  ASSERT_EQ(s.plots.size(), 1u);
  EvalReport r;
  r.name = "a";
  r.confusion["doorknob"]["doorknob"] = 3;
  r.confusion["doorknob"]["none"] = 1;
  std::string md;
  const auto plots = eval::render_plots(s, {r}, {}, &md);
  ASSERT_EQ(plots.size(), 1u);
  EXPECT_EQ(plots[0].first, "p.svg");
  EXPECT_NE(md.find("](p.svg)"), std::string::npos);
  EXPECT_DOUBLE_EQ(eval::metric(r, "accuracy"), 75.0);
}

// The regression suite: floors (`expect`) and drift from the golden figures.
// The real development set (tests/data/real_devset, four sensors) through the
// same graph as the simulator: today's floors in configs/eval/real.yaml hold.
TEST(RealSuite, PaperGraphHoldsItsFloorsOnRealDepth) {
  const fs::path dir = temp_path("graspflow_real_suite");
  const auto r = run_command(std::string(GRASPFLOW_CLI) + " eval --suite " GRASPFLOW_SOURCE_DIR
                             "/configs/eval/real.yaml --check --report " + dir.string());
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(dir / "report.json");
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j["sequences"].size(), 6u);
  EXPECT_EQ(j["total"]["frames"].get<int>(), 58);
  // Every labelled object is scored and precision is reported.
  EXPECT_GT(j["total"]["objects"]["truth"].get<int>(), 0);
  EXPECT_GE(j["total"]["objects"]["precision"].get<double>(), 0.0);
}

TEST(RegressionSuite, PaperGraphHoldsItsFiguresOnEveryMode) {
  const eval::Suite suite = eval::load_suite(GRASPFLOW_SOURCE_DIR "/configs/eval/regression.yaml");
  std::ifstream golden_in(GRASPFLOW_TEST_DATA_DIR "/golden/regression.json");
  ASSERT_TRUE(golden_in) << "golden file missing";
  const auto golden = nlohmann::json::parse(golden_in);
  std::set<std::string> modes;
  for (const auto& q : suite.sequences) {
    const fs::path dir = temp_path("graspflow_regression_" + q.name);
    fs::remove_all(dir);
    eval::record(q, dir.string());
    eval::SequenceRun run;
    run.graph = suite.graph;
    run.input = dir.string();
    run.name = q.name;
    run.sets = {"overlay.every=1000", "results.path=" + (dir / "r.jsonl").string()};
    const EvalReport r = eval::evaluate_sequence(run);
    for (const auto& [truth, row] : r.confusion)
      for (const auto& [est, n] : row) modes.insert(est);
    for (const auto& failure : eval::check(r, q.expect)) ADD_FAILURE() << failure;
    // Golden: same figures within stated tolerances.
    const nlohmann::json* g = nullptr;
    for (const auto& s : golden["sequences"])
      if (s["name"] == q.name) g = &s;
    ASSERT_NE(g, nullptr) << q.name << " not in the golden file";
    EXPECT_EQ((*g)["frames"].get<std::size_t>(), r.frames) << q.name;
    // Mode decisions: at most one frame differs.
    EXPECT_NEAR((*g)["overall_accuracy"].get<double>(), r.overall_accuracy(),
                1.0 / static_cast<double>(r.frames) + 1e-9)
        << q.name;
    EXPECT_NEAR((*g)["objects"]["recall"].get<double>(), r.recall(), 0.10) << q.name;
    const Stats grasp = Stats::of(r.grasp_error_mm);
    EXPECT_NEAR((*g)["grasp_error_mm"]["median"].get<double>(), grasp.median, 2.0) << q.name;
    EXPECT_NEAR((*g)["width_error_mm"]["median"].get<double>(), Stats::of(r.width_error_mm).median, 2.0)
        << q.name;
    std::cout << "[ regression ] " << eval::summary(r);
  }
  std::string list;
  for (const auto& m : modes) list += m + " ";
  std::cout << "[ regression ] modes exercised: " << list << "\n";
  for (const char* m : {"tabletop", "doorknob", "pot_handle"}) EXPECT_TRUE(modes.count(m)) << m;
}

}  // namespace
}  // namespace graspflow::test
