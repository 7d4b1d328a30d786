#include "suite.h"

#include <cmath>
#include <filesystem>
#include <optional>

#include <nlohmann/json.hpp>

#include "eval/noise.h"
#include "eval/plot.h"
#include "graspflow/graph.h"
#include "builtin/result_sinks.h"
#include "sim/record.h"
#include "graspflow/config.h"
#include "io/data_path.h"

namespace graspflow::eval {
namespace fs = std::filesystem;

namespace {

// nullopt when `path` exists; else why not: "" (it does not), or ": " and
// the reason when the file system cannot even look (a name too long, a
// component that is a file), which the throwing fs::exists would have made
// an exception instead of the file's error.
std::optional<std::string> why_missing(const std::string& path) {
  std::error_code ec;
  if (fs::exists(path, ec)) return std::nullopt;
  return ec ? ": " + ec.message() : std::string();
}

std::string relative_to(const std::string& file, const std::string& path) {
  if (path.empty() || fs::path(path).is_absolute()) return path;
  return (fs::path(file).parent_path() / path).lexically_normal().string();
}

}  // namespace

namespace {

struct SuiteFields {
  std::string name, graph;
  std::int64_t seed = 1;
  std::vector<std::string> cameras;
  void visit(ParamVisitor& v) {
    v.field("name", name, "suite name (default: the file's stem)");
    v.field("graph", graph, "graph file, relative to the suite file (required)");
    v.field("seed", seed, "default recording seed of the sequences", Limits::at_least(0));
    v.field("cameras", cameras,
            "camera files, relative to the suite file: every scene sequence without a camera of its own "
            "is recorded once by each, named 'NAME @ CAMERA'");
  }
};

struct SequenceFields {
  std::string name, scene, input, paper, camera;
  std::int64_t seed = 1;
  int frames = 0, every = 1;
  std::vector<std::string> sets, then;
  void visit(ParamVisitor& v) {
    v.field("name", name, "sequence name (default: the scene's stem); unique in the suite");
    v.field("scene", scene, "scene file to record, relative to the suite file (this or 'input')");
    v.field("camera", camera, "camera file the scene is recorded by, relative to the suite file (default: the scene's)");
    v.field("input", input,
            "a recording (folder with groundtruth.jsonl) to evaluate as it is, relative to the suite file");
    v.field("seed", seed, "recording seed (default: the suite's)", Limits::at_least(0));
    v.field("frames", frames, "frames to record (0: the scene's)", Limits::range(0, 1000000));
    v.field("every", every, "keep every n-th frame", Limits::range(1, 1000));
    v.field("set", sets, "NODE.PARAM=VALUE overrides for this sequence's run");
    v.field("then", then, "scenes recorded after it in the same sequence (mode changes)");
    v.field("paper", paper, "the paper's figure, shown beside ours");
  }
};

struct ExpectFields {
  double accuracy = std::nan(""), recall = std::nan(""), precision = std::nan(""),
         grasp_median_mm = std::nan(""), intent = std::nan("");
  void visit(ParamVisitor& v) {
    v.field("accuracy", accuracy, "overall mode accuracy at least", Limits::range(0, 1));
    v.field("recall", recall, "object recall at least", Limits::range(0, 1));
    v.field("precision", precision, "object precision at least (share of detections that are a true object)",
            Limits::range(0, 1));
    v.field("grasp_median_mm", grasp_median_mm, "grasp error median at most (mm)", Limits::at_least(0));
    v.field("intent", intent, "share of the frames within 30 cm of the true target whose target is it, at least",
            Limits::range(0, 1));
  }
};

struct NoiseFields {
  std::string camera;
  std::vector<double> distances{0.3, 0.6, 0.9};
  int frames = 3;
  void visit(ParamVisitor& v) {
    v.field("camera", camera, "camera file, relative to the suite file");
    v.field("distances", distances, "wall distances (m)", Limits::at_least(1e-3));
    v.field("frames", frames, "frames per distance", Limits::range(1, 10000));
  }
};

struct PlotFields {
  PlotDef d;
  bool x_is_list = true;
  void visit(ParamVisitor& v) {
    v.field("name", d.name, "plot name (the SVG's file name; required)");
    v.field("kind", d.kind, "distance: error by distance of one sequence; sweep: metrics over sequences",
            Limits::one_of({"distance", "sweep"}));
    v.field("title", d.title, "title (default: the name)");
    v.field("x_label", d.x_label, "x axis label");
    v.field("y_label", d.y_label, "y axis label");
    v.field("sequence", d.sequence, "kind distance: the sequence");
    v.field("sequences", d.sequences, "kind sweep: the sequences, one x value each");
    if (x_is_list) v.field("x", d.x, "kind sweep: x per sequence, or 'support_hidden'");
    v.field("y", d.y, "kind sweep: metrics (accuracy, recall, precision, grasp_median_mm, grasp_p95_mm, width_median_mm)");
  }
};

}  // namespace

Suite load_suite(const std::string& path) {
  ConfigFile file(path, "evaluation suite");
  file.check();
  const ConfigSection root = file.root();
  Suite s;
  SuiteFields f;
  f.name = fs::path(path).stem().string();
  root.read(f, {"sequences", "plots", "noise"});
  s.name = f.name;
  s.graph = relative_to(path, f.graph);
  if (f.graph.empty()) root.error("", "'graph' is required");
  auto scene_file = [&](const ConfigSection& at, const char* key, const std::string& given) {
    const std::string abs = relative_to(path, given);
    if (const auto why = why_missing(abs)) at.error(key, "no scene file " + abs + *why);
    return abs;
  };
  std::vector<std::pair<std::string, std::string>> cameras;  // (absolute path, stem)
  for (const auto& c : f.cameras) {
    const std::string abs = relative_to(path, c);
    if (const auto why = why_missing(abs)) root.error("cameras", "no camera file " + abs + *why);
    cameras.emplace_back(abs, fs::path(abs).stem().string());
  }
  const std::vector<ConfigSection> seqs = root.list("sequences");
  if (seqs.empty()) root.error("sequences", "'sequences' must be a non-empty list");
  for (const ConfigSection& n : seqs) {
    SequenceFields q;
    q.seed = f.seed;
    n.read(q, {"expect"});
    SuiteSequence out;
    if (q.scene.empty() == q.input.empty()) {
      n.error("", q.scene.empty() ? "a sequence needs a 'scene' to record or an 'input' recording"
                                  : "give 'scene' or 'input', not both");
      continue;
    }
    if (!q.input.empty()) {
      out.input = relative_to(path, q.input);
      if (const auto why = why_missing((fs::path(out.input) / "groundtruth.jsonl").string()))
        n.error("input", "no recording with ground truth at " + out.input + " (no groundtruth.jsonl" + *why + ")");
      if (!q.then.empty()) n.error("then", "'then' records scenes; a recording is evaluated as it is");
      out.name = q.name.empty() ? fs::path(out.input).filename().string() : q.name;
    } else {
      out.scene = scene_file(n, "scene", q.scene);
      out.name = q.name.empty() ? fs::path(out.scene).stem().string() : q.name;
    }
    if (!q.camera.empty()) {
      if (!q.input.empty()) n.error("camera", "'camera' records a scene; a recording has its own camera.yaml");
      out.camera = relative_to(path, q.camera);
      if (const auto why = why_missing(out.camera)) n.error("camera", "no camera file " + out.camera + *why);
    }
    out.seed = static_cast<std::uint64_t>(q.seed);
    out.frames = q.frames;
    out.every = q.every;
    out.sets = q.sets;
    out.paper = q.paper;
    for (const auto& t : q.then) out.then.push_back(scene_file(n, "then", t));
    if (auto e = n.section("expect")) {
      ExpectFields x;
      e->read(x);
      if (!std::isnan(x.accuracy)) out.expect.accuracy = x.accuracy;
      if (!std::isnan(x.recall)) out.expect.recall = x.recall;
      if (!std::isnan(x.precision)) out.expect.precision = x.precision;
      if (!std::isnan(x.grasp_median_mm)) out.expect.grasp_median_mm = x.grasp_median_mm;
      if (!std::isnan(x.intent)) out.expect.intent = x.intent;
    }
    // The suite's cameras: one sequence per camera for a scene without its own.
    std::vector<SuiteSequence> expanded;
    if (cameras.empty() || !out.input.empty() || !out.camera.empty()) {
      expanded.push_back(std::move(out));
    } else {
      for (const auto& [cam, stem] : cameras) {
        SuiteSequence c = out;
        c.camera = cam;
        c.name = out.name + " @ " + stem;
        expanded.push_back(std::move(c));
      }
    }
    for (auto& e : expanded) {
      for (const auto& other : s.sequences)
        if (other.name == e.name) n.error("name", "duplicate sequence name '" + e.name + "'");
      s.sequences.push_back(std::move(e));
    }
  }
  if (auto nz = root.section("noise")) {
    NoiseFields x;
    nz->read(x);
    s.noise.camera = relative_to(path, x.camera);
    if (const auto why = why_missing(s.noise.camera)) nz->error("camera", "no camera file " + s.noise.camera + *why);
    s.noise.distances = x.distances;
    s.noise.frames = x.frames;
  }
  if (root.has("plots") && !root.is_scalar("plots") && root.list("plots").empty())
    root.error("plots", "'plots' must be a list of plots");
  for (const ConfigSection& n : root.list("plots")) {
    PlotFields pf;
    pf.x_is_list = !n.is_scalar("x");
    n.read(pf, pf.x_is_list ? std::vector<std::string>{} : std::vector<std::string>{"x"});
    PlotDef d = std::move(pf.d);
    if (d.title.empty()) d.title = d.name;
    if (d.name.empty()) n.error("", "a plot needs a 'name'");
    auto known = [&](const std::string& seq, const char* key) {
      for (const auto& q : s.sequences)
        if (q.name == seq) return;
      n.error(key, "no sequence named '" + seq + "'");
    };
    if (d.kind == "distance") {
      known(d.sequence, "sequence");
    } else if (d.kind == "sweep") {
      for (const auto& q : d.sequences) known(q, "sequences");
      if (!pf.x_is_list) {
        d.x_from = n.text("x");
        if (d.x_from != "support_hidden") n.error("x", "x is a list of numbers or 'support_hidden'");
      } else if (d.x.size() != d.sequences.size()) {
        n.error("x", "'x' needs one value per sequence");
      }
      if (d.y.empty()) d.y = {"accuracy"};
      for (const auto& m : d.y) {
        try {
          metric(EvalReport{}, m);
        } catch (const std::invalid_argument& e) {
          n.error("y", e.what());
        }
      }
    } else if (d.kind.empty()) {
      n.error("", "plot kind must be 'distance' or 'sweep'");
    }
    s.plots.push_back(std::move(d));
  }
  file.check();
  return s;
}

NoiseReport run_noise(const NoiseDef& def, std::uint64_t seed) {
  NoiseReport out;
  if (def.camera.empty()) return out;
  const auto noise = planar_noise(sources::load_camera(def.camera), def.distances, def.frames, seed);
  nlohmann::ordered_json j = nlohmann::ordered_json::array();
  std::string md =
      "| distance (cm) | residuals | std (mm) | camera model's Gaussian std (mm) | mean (mm) |\n"
      "|---|---|---|---|---|\n";
  Series measured{"measured (plane fit residuals)", {}}, model{"camera model (Gaussian part)", {}};
  char buf[160];
  for (const auto& n : noise) {
    std::snprintf(buf, sizeof buf, "| %.0f | %zu | %.2f | %.2f | %.2f |\n", 100 * n.distance, n.points, n.std_mm,
                  n.model_std_mm, n.mean_mm);
    md += buf;
    measured.points.emplace_back(100 * n.distance, n.std_mm);
    model.points.emplace_back(100 * n.distance, n.model_std_mm);
    j.push_back({{"distance_m", n.distance}, {"points", n.points}, {"std_mm", n.std_mm}, {"mean_mm", n.mean_mm},
                 {"model_std_mm", n.model_std_mm}, {"bin_mm", n.bin_mm}, {"lo_mm", n.lo_mm},
                 {"histogram", n.histogram}});
  }
  out.plots.emplace_back("noise_std_by_distance.svg",
                         line_plot_svg({"Planar noise against distance (paper Fig. 9: 5-8 mm)",
                                        "distance to the wall (cm)", "std of plane residuals (mm)"},
                                       {measured, model}));
  // Histograms (density per mm) with the best-fit Gaussian (paper Fig. 8), at
  // up to three distances.
  std::vector<Series> hist;
  for (std::size_t k = 0; k < noise.size(); k += std::max<std::size_t>(1, noise.size() / 3)) {
    const auto& n = noise[k];
    if (n.points == 0) continue;
    Series h{std::to_string(static_cast<int>(std::lround(100 * n.distance))) + " cm", {}};
    Series g{"Gaussian fit", {}};
    for (std::size_t b = 0; b < n.histogram.size(); ++b) {
      const double x = n.lo_mm + (static_cast<double>(b) + 0.5) * n.bin_mm;
      h.points.emplace_back(x, static_cast<double>(n.histogram[b]) / static_cast<double>(n.points) / n.bin_mm);
      const double z = (x - n.mean_mm) / std::max(n.std_mm, 1e-9);
      g.points.emplace_back(x, std::exp(-0.5 * z * z) / (n.std_mm * std::sqrt(2 * M_PI)));
    }
    g.name = h.name + " Gaussian fit";
    hist.push_back(std::move(h));
    hist.push_back(std::move(g));
    if (hist.size() >= 6) break;
  }
  out.plots.emplace_back("noise_histogram.svg",
                         line_plot_svg({"Planar noise histograms with Gaussian fits (paper Fig. 8)",
                                        "residual from the fitted plane (mm)", "density (1/mm)"},
                                       hist));
  out.markdown = md + "\n![noise std](noise_std_by_distance.svg)\n\n![noise histogram](noise_histogram.svg)\n";
  out.json = j.dump(2) + "\n";
  return out;
}

double metric(const EvalReport& r, const std::string& name) {
  if (name == "accuracy") return 100.0 * std::max(0.0, r.overall_accuracy());
  if (name == "recall") return 100.0 * std::max(0.0, r.recall());
  if (name == "precision") return 100.0 * std::max(0.0, r.precision());
  if (name == "grasp_median_mm") return Stats::of(r.grasp_error_mm).median;
  if (name == "grasp_p95_mm") return Stats::of(r.grasp_error_mm).p95;
  if (name == "width_median_mm") return Stats::of(r.width_error_mm).median;
  throw std::invalid_argument("unknown metric '" + name +
                              "' (accuracy, recall, precision, grasp_median_mm, grasp_p95_mm, width_median_mm)");
}

std::vector<std::pair<std::string, std::string>> render_plots(const Suite& suite,
                                                              const std::vector<EvalReport>& reports,
                                                              const EvalOptions& options,
                                                              std::string* markdown) {
  auto find = [&](const std::string& name) -> const EvalReport* {
    for (const auto& r : reports)
      if (r.name == name) return &r;
    return nullptr;
  };
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& d : suite.plots) {
    PlotSpec spec{d.title, d.x_label, d.y_label};
    std::vector<Series> series;
    if (d.kind == "distance") {
      const EvalReport* r = find(d.sequence);
      if (r == nullptr) continue;
      Series med{"median", {}}, p95{"p95", {}};
      for (const auto& b : by_distance(*r, options.distance_bin)) {
        const double x = 100.0 * (b.lo + 0.5 * options.distance_bin);  // bin centre, cm
        const Stats s = Stats::of(b.errors);
        med.points.emplace_back(x, s.median);
        p95.points.emplace_back(x, s.p95);
      }
      series = {med, p95};
      if (spec.x_label.empty()) spec.x_label = "distance to the object (cm)";
      if (spec.y_label.empty()) spec.y_label = "grasp point error (mm)";
    } else {
      for (const auto& m : d.y) series.push_back({m, {}});
      for (std::size_t i = 0; i < d.sequences.size(); ++i) {
        const EvalReport* r = find(d.sequences[i]);
        if (r == nullptr) continue;
        double x = d.x.empty() ? 0.0 : d.x[i];
        if (d.x_from == "support_hidden") {
          if (r->support_hidden.empty()) continue;
          double sum = 0;
          for (double h : r->support_hidden) sum += h;
          x = 100.0 * sum / static_cast<double>(r->support_hidden.size());
        }
        for (std::size_t k = 0; k < d.y.size(); ++k) series[k].points.emplace_back(x, metric(*r, d.y[k]));
      }
    }
    out.emplace_back(d.name + ".svg", line_plot_svg(spec, series));
    if (markdown != nullptr) *markdown += "![" + d.title + "](" + d.name + ".svg)\n\n";
  }
  return out;
}

int record(const SuiteSequence& q, const std::string& out_dir) {
  sources::RecordOptions rec;
  rec.scene = q.scene;
  rec.camera = q.camera;
  rec.then = q.then;
  rec.out_dir = out_dir;
  rec.overwrite = true;  // the suite's own work folder: a rerun records it anew
  if (q.frames > 0) rec.frames = q.frames;
  rec.seed = q.seed;
  rec.every = q.every;
  return sources::record_sequence(rec);
}

EvalReport evaluate_sequence(const SequenceRun& r) {
  LoadOptions load;
  load.without_file_sinks = true;  // results only where told: output_jsonl
  for (const auto& s : r.sets) load.overrides.push_back(Override::parse(s));
  const auto reader = reader_for(r.input);
  if (!reader) throw std::invalid_argument(r.input + ": no registered reader accepts this path");
  load.source_type = *reader;
  load.source_params_yaml = "{path: '" + r.input + "'}";
  if (!r.output_jsonl.empty()) load.type_overrides.push_back(sinks::jsonl_output(r.output_jsonl));
  Graph graph = Graph::load(r.graph, load);
  Evaluator ev(r.name, r.options);
  RunOptions options;
  options.on_frame_values = [&](const FrameRecord& f, const FrameValues& v) {
    ev.add(f, v.get<Objects>(r.objects_ref), v.get<GroundTruth>(r.truth_ref));
    if (r.on_frame) r.on_frame(f);
  };
  graph.run(options);
  return ev.finish();
}

std::vector<std::string> check(const EvalReport& r, const Expectation& e) {
  std::vector<std::string> out;
  char buf[256];
  if (e.accuracy && r.overall_accuracy() < *e.accuracy) {
    std::snprintf(buf, sizeof buf, "%s: mode accuracy %.3f < %.3f", r.name.c_str(), r.overall_accuracy(), *e.accuracy);
    out.emplace_back(buf);
  }
  if (e.recall && r.recall() < *e.recall) {
    std::snprintf(buf, sizeof buf, "%s: object recall %.3f < %.3f", r.name.c_str(), r.recall(), *e.recall);
    out.emplace_back(buf);
  }
  if (e.precision && r.precision() < *e.precision) {
    std::snprintf(buf, sizeof buf, "%s: object precision %.3f < %.3f", r.name.c_str(), r.precision(), *e.precision);
    out.emplace_back(buf);
  }
  if (e.intent && !(r.intent() >= *e.intent)) {
    std::snprintf(buf, sizeof buf, "%s: intent %.3f < %.3f (%zu frames)", r.name.c_str(), r.intent(), *e.intent,
                  r.intent_frames);
    out.emplace_back(buf);
  }
  if (e.grasp_median_mm) {
    const Stats g = Stats::of(r.grasp_error_mm);
    if (g.n == 0 || g.median > *e.grasp_median_mm) {
      std::snprintf(buf, sizeof buf, "%s: grasp error median %.1f mm > %.1f mm (%zu objects)", r.name.c_str(),
                    g.n ? g.median : 0.0, *e.grasp_median_mm, g.n);
      out.emplace_back(buf);
    }
  }
  return out;
}

}  // namespace graspflow::eval
