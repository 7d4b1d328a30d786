// Evaluation suites (configs/eval/*.yaml): which simulated sequences to record
// (or recordings to read) and evaluate a graph on, and the figures a
// regression run must reach.
//
//   name: paper
//   graph: ../../graphs/paper.yaml          # relative to the suite file
//   seed: 2                                 # default for every sequence
//   sequences:
//     - {name: desk, input: ../../tests/data/real_devset/tum_fr1_xyz_desk}  # a recording, as it is
//     - {name: kitchen, scene: ../scenes/crowded_table.yaml, frames: 120, every: 1,
//        seed: 3, set: ["cloud.max_range=1.2"],
//        expect: {accuracy: 0.99, grasp_median_mm: 35}, paper: "100 %",
//        then: [../scenes/door_knob.yaml]}      # recorded next: the true mode changes
//     - {name: door, scene: ../scenes/door_knob.yaml, camera: ../cameras/kinect_v1.yaml}
//   cameras: [../cameras/a.yaml, ../cameras/b.yaml]  # every scene sequence without a camera
//                                                    # of its own, once per camera: "NAME @ a"
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "eval/evaluation.h"

namespace graspflow::eval {

struct Expectation {
  std::optional<double> accuracy;         ///< overall mode accuracy at least
  std::optional<double> recall;           ///< object recall at least
  std::optional<double> precision;        ///< object precision at least
  std::optional<double> grasp_median_mm;  ///< grasp error median at most
  std::optional<double> intent;           ///< intent (target right within 30 cm) at least
};

struct SuiteSequence {
  std::string name;
  std::string scene;          ///< absolute after loading; "" when `input` is given
  std::string input;          ///< a recording to evaluate as it is (absolute), instead of a scene
  std::vector<std::string> then;  ///< scenes recorded after it (absolute): mode changes
  std::string camera;         ///< camera file the scene is recorded by (absolute); "" = the scene's
  std::uint64_t seed = 1;
  int frames = 0;             ///< 0: the scene's
  int every = 1;
  std::vector<std::string> sets;  ///< NODE.PARAM=VALUE for this sequence's run
  Expectation expect;
  std::string paper;          ///< the paper's figure, shown beside ours in the report
};

/// A figure of the report:
///   {name: fig7, kind: distance, sequence: S, title: ..}  grasp error (median, p95) per distance bin
///   {name: occ, kind: sweep, sequences: [A, B, ..], x: [..] | support_hidden, y: [accuracy, recall],
///    x_label: .., y_label: .., title: ..}                one series per y metric over the sequences
/// y metrics: accuracy, recall, precision (%), grasp_median_mm, grasp_p95_mm, width_median_mm.
struct PlotDef {
  std::string name, kind, title, x_label, y_label;
  std::string sequence;                  ///< kind distance
  std::vector<std::string> sequences;    ///< kind sweep
  std::vector<double> x;                 ///< kind sweep; empty: x_from
  std::string x_from;                    ///< "support_hidden": the measured hidden share (%)
  std::vector<std::string> y;
};

/// The planar-noise experiment (Figs. 8, 9): `noise: {camera: CAM.yaml,
/// distances: [0.2, ...], frames: 3}`.
struct NoiseDef {
  std::string camera;          ///< absolute after loading; "" = no experiment
  std::vector<double> distances;
  int frames = 3;
};

struct Suite {
  std::string name;
  std::string graph;          ///< absolute after loading
  std::vector<SuiteSequence> sequences;
  std::vector<PlotDef> plots;
  NoiseDef noise;
};

/// Runs the suite's noise experiment: (file name, SVG) plots, Markdown, JSON text.
struct NoiseReport {
  std::vector<std::pair<std::string, std::string>> plots;
  std::string markdown, json;
};
NoiseReport run_noise(const NoiseDef& noise, std::uint64_t seed);

/// A report metric by name (see PlotDef); throws std::invalid_argument for an unknown one.
double metric(const EvalReport& report, const std::string& name);

/// The suite's plots as (file name, SVG text), and Markdown that shows them.
std::vector<std::pair<std::string, std::string>> render_plots(const Suite& suite,
                                                              const std::vector<EvalReport>& reports,
                                                              const EvalOptions& options,
                                                              std::string* markdown);

/// Reads a suite file; errors name file:line:column (ConfigError).
Suite load_suite(const std::string& path);

struct SequenceRun {
  std::string graph;
  std::string input;                 ///< a folder or file a registered reader accepts
  std::string name;
  std::vector<std::string> sets;
  std::string objects_ref = "gate/objects";  ///< node/port of the Objects result
  std::string truth_ref = "source/truth";      ///< node/port of the GroundTruth
  std::string output_jsonl;          ///< "" = none (the graph's file sinks are left out)
  EvalOptions options;
  /// Called every frame (progress display).
  std::function<void(const FrameRecord&)> on_frame;
};

/// Records a suite sequence (scene, then, frames, every, seed; not one with an `input`) into out_dir;
/// returns the number of frames written.
int record(const SuiteSequence& sequence, const std::string& out_dir);

/// Runs the graph over one sequence and evaluates every frame.
EvalReport evaluate_sequence(const SequenceRun& run);

/// Failed expectations of a sequence, one line each ("" when all hold).
std::vector<std::string> check(const EvalReport& report, const Expectation& expect);

}  // namespace graspflow::eval
