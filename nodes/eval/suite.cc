#include "suite.h"

#include <filesystem>

#include "graspflow/graph.h"
#include "sources/yaml_util.h"

namespace graspflow::eval {
namespace fs = std::filesystem;
using sources::ConfigError;
using sources::read_value;
using sources::where;

namespace {

std::string relative_to(const std::string& file, const std::string& path) {
  if (path.empty() || fs::path(path).is_absolute()) return path;
  return (fs::path(file).parent_path() / path).lexically_normal().string();
}

void check_keys(const YAML::Node& n, const std::vector<std::string>& keys, const std::string& file,
                const std::string& what) {
  for (const auto& kv : n) {
    const auto k = kv.first.as<std::string>();
    if (std::find(keys.begin(), keys.end(), k) == keys.end()) {
      std::string list;
      for (const auto& key : keys) list += (list.empty() ? "" : ", ") + key;
      throw ConfigError(where(kv.first, file) + ": unknown key '" + k + "' in " + what +
                        " (valid: " + list + ")");
    }
  }
}

}  // namespace

Suite load_suite(const std::string& path) {
  const YAML::Node root = sources::load_yaml_file(path, "evaluation suite");
  if (!root.IsMap()) throw ConfigError(path + ": an evaluation suite is a map");
  check_keys(root, {"name", "graph", "seed", "sequences"}, path, "the suite");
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
    check_keys(n, {"name", "scene", "seed", "frames", "every", "set", "expect", "paper"}, path, "a sequence");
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
  return s;
}

EvalReport evaluate_sequence(const SequenceRun& r) {
  LoadOptions load;
  for (const auto& s : r.sets) load.overrides.push_back(Override::parse(s));
  const auto reader = reader_for(r.input);
  if (!reader) throw std::invalid_argument(r.input + ": no registered reader accepts this path");
  load.source_type = *reader;
  load.source_params_yaml = "{path: '" + r.input + "'}";
  if (!r.output_jsonl.empty()) load.output_jsonl = r.output_jsonl;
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
