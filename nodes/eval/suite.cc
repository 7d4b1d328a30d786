#include "suite.h"

#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "eval/noise.h"
#include "eval/plot.h"
#include "graspflow/graph.h"
#include "builtin/result_sinks.h"
#include "sim/record.h"
#include "io/yaml_util.h"

namespace graspflow::eval {
namespace fs = std::filesystem;
using sources::check_keys;
using sources::ConfigError;
using sources::read_value;
using sources::where;

namespace {

std::string relative_to(const std::string& file, const std::string& path) {
  if (path.empty() || fs::path(path).is_absolute()) return path;
  return (fs::path(file).parent_path() / path).lexically_normal().string();
}

}  // namespace

Suite load_suite(const std::string& path) {
  const YAML::Node root = sources::load_yaml_file(path, "evaluation suite");
  if (!root.IsMap()) throw ConfigError(path + ": an evaluation suite is a map");
  check_keys(root, {"name", "graph", "seed", "sequences", "plots", "noise"}, path, "the suite");
  Suite s;
  s.name = read_value<std::string>(root, "name", fs::path(path).stem().string(), path);
  s.graph = relative_to(path, read_value<std::string>(root, "graph", "", path));
  if (s.graph.empty()) throw ConfigError(path + ": 'graph' is required");
  const auto seed = read_value<std::uint64_t>(root, "seed", 1, path);
  const YAML::Node seqs = root["sequences"];
  if (!seqs || !seqs.IsSequence() || seqs.size() == 0)
    throw ConfigError(path + ": 'sequences' must be a non-empty list");
  for (const auto& n : seqs) {
    if (!n.IsMap()) throw ConfigError(where(n, path) + ": a sequence is a map");
    check_keys(n, {"name", "scene", "seed", "frames", "every", "set", "expect", "paper", "then"}, path, "a sequence");
    SuiteSequence q;
    q.scene = read_value<std::string>(n, "scene", "", path);
    if (q.scene.empty()) throw ConfigError(where(n, path) + ": 'scene' is required");
    q.scene = relative_to(path, q.scene);
    if (!fs::exists(q.scene)) throw ConfigError(where(n["scene"], path) + ": no scene file " + q.scene);
    q.name = read_value<std::string>(n, "name", fs::path(q.scene).stem().string(), path);
    q.seed = read_value<std::uint64_t>(n, "seed", seed, path);
    q.frames = read_value<int>(n, "frames", 0, path);
    q.every = read_value<int>(n, "every", 1, path);
    if (q.frames < 0 || q.every < 1)
      throw ConfigError(where(n, path) + ": 'frames' must be >= 0 and 'every' >= 1");
    q.sets = read_value<std::vector<std::string>>(n, "set", {}, path);
    q.paper = read_value<std::string>(n, "paper", "", path);
    for (const auto& t : read_value<std::vector<std::string>>(n, "then", {}, path)) {
      q.then.push_back(relative_to(path, t));
      if (!fs::exists(q.then.back())) throw ConfigError(where(n["then"], path) + ": no scene file " + q.then.back());
    }
    if (const YAML::Node e = n["expect"]) {
      check_keys(e, {"accuracy", "recall", "grasp_median_mm"}, path, "'expect'");
      if (e["accuracy"]) q.expect.accuracy = read_value<double>(e, "accuracy", 0, path);
      if (e["recall"]) q.expect.recall = read_value<double>(e, "recall", 0, path);
      if (e["grasp_median_mm"]) q.expect.grasp_median_mm = read_value<double>(e, "grasp_median_mm", 0, path);
    }
    for (const auto& other : s.sequences)
      if (other.name == q.name) throw ConfigError(where(n, path) + ": duplicate sequence name '" + q.name + "'");
    s.sequences.push_back(std::move(q));
  }
  if (const YAML::Node nz = root["noise"]) {
    check_keys(nz, {"camera", "distances", "frames"}, path, "'noise'");
    s.noise.camera = relative_to(path, read_value<std::string>(nz, "camera", "", path));
    if (!fs::exists(s.noise.camera)) throw ConfigError(where(nz, path) + ": no camera file " + s.noise.camera);
    s.noise.distances = read_value<std::vector<double>>(nz, "distances", {0.3, 0.6, 0.9}, path);
    s.noise.frames = read_value<int>(nz, "frames", 3, path);
    for (double d : s.noise.distances)
      if (!(d > 0)) throw ConfigError(where(nz, path) + ": distances must be > 0");
    if (s.noise.frames < 1) throw ConfigError(where(nz, path) + ": frames must be >= 1");
  }
  if (const YAML::Node plots = root["plots"]) {
    if (!plots.IsSequence()) throw ConfigError(where(plots, path) + ": 'plots' must be a list");
    for (const auto& n : plots) {
      check_keys(n, {"name", "kind", "title", "x_label", "y_label", "sequence", "sequences", "x", "y"}, path,
                 "a plot");
      PlotDef d;
      d.name = read_value<std::string>(n, "name", "", path);
      d.kind = read_value<std::string>(n, "kind", "", path);
      d.title = read_value<std::string>(n, "title", d.name, path);
      d.x_label = read_value<std::string>(n, "x_label", "", path);
      d.y_label = read_value<std::string>(n, "y_label", "", path);
      if (d.name.empty()) throw ConfigError(where(n, path) + ": a plot needs a 'name'");
      auto known = [&](const std::string& seq, const YAML::Node& at) {
        for (const auto& q : s.sequences)
          if (q.name == seq) return;
        throw ConfigError(where(at, path) + ": no sequence named '" + seq + "'");
      };
      if (d.kind == "distance") {
        d.sequence = read_value<std::string>(n, "sequence", "", path);
        known(d.sequence, n);
      } else if (d.kind == "sweep") {
        d.sequences = read_value<std::vector<std::string>>(n, "sequences", {}, path);
        for (const auto& q : d.sequences) known(q, n);
        if (n["x"] && n["x"].IsScalar()) {
          d.x_from = read_value<std::string>(n, "x", "", path);
          if (d.x_from != "support_hidden")
            throw ConfigError(where(n["x"], path) + ": x is a list of numbers or 'support_hidden'");
        } else {
          d.x = read_value<std::vector<double>>(n, "x", {}, path);
          if (d.x.size() != d.sequences.size())
            throw ConfigError(where(n, path) + ": 'x' needs one value per sequence");
        }
        d.y = read_value<std::vector<std::string>>(n, "y", {"accuracy"}, path);
        for (const auto& m : d.y) {
          try {
            metric(EvalReport{}, m);
          } catch (const std::invalid_argument& e) {
            throw ConfigError(where(n["y"], path) + ": " + e.what());
          }
        }
      } else {
        throw ConfigError(where(n, path) + ": plot kind must be 'distance' or 'sweep'");
      }
      s.plots.push_back(std::move(d));
    }
  }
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
  if (name == "grasp_median_mm") return Stats::of(r.grasp_error_mm).median;
  if (name == "grasp_p95_mm") return Stats::of(r.grasp_error_mm).p95;
  if (name == "width_median_mm") return Stats::of(r.width_error_mm).median;
  throw std::invalid_argument("unknown metric '" + name +
                              "' (accuracy, recall, grasp_median_mm, grasp_p95_mm, width_median_mm)");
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
  rec.then = q.then;
  rec.out_dir = out_dir;
  if (q.frames > 0) rec.frames = q.frames;
  rec.seed = q.seed;
  rec.every = q.every;
  return sources::record_sequence(rec);
}

EvalReport evaluate_sequence(const SequenceRun& r) {
  LoadOptions load;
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
