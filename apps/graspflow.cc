// graspflow: run, validate, document and draw YAML graph files.
//
//   graspflow run GRAPH [--set NODE.PARAM=VALUE]... [--input PATH] [--output FILE.jsonl]
//                 [--frames N] [--profile F.json] [--trace F.json] [--log-level L]
//   graspflow validate GRAPH
//   graspflow nodes [TYPE]
//   graspflow devices
//   graspflow dot GRAPH
//   graspflow record SCENE.yaml --out DIR [--frames N] [--seed S] [--camera CAM.yaml] [--then SCENE]...
//                    [--format tum|fakenect|realsense]
//   graspflow eval [GRAPH] (--input SEQ... | --suite SUITE.yaml) [--report DIR] [--check]
//   graspflow bench GRAPH [--input PATH] [--frames N] [--threads 1,2] [--repeat R] [--json F]
//
// Exit codes: 0 ok, 2 bad usage or invalid graph, 1 runtime failure.
#include <CLI/CLI.hpp>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <sys/resource.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdint>
#include <csignal>
#include <filesystem>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "builtin/builtin.h"
#include "builtin/result_sinks.h"
#include "graspflow/graph.h"
#include "eval_command.h"
#include "graspflow/trace_file.h"
#include "write_file.h"
#ifdef GRASPFLOW_HAVE_VIEWER
#include "viewer/live_view.h"
#endif
#include "sim/record.h"
#ifdef GRASPFLOW_HAVE_FREENECT
#include "builtin/freenect_source.h"
#endif
#ifdef GRASPFLOW_HAVE_OPENNI2
#include "builtin/openni2_source.h"
#endif

namespace {

std::string version_string() {
  const std::string git = GRASPFLOW_GIT;
  return std::string("graspflow ") + GRASPFLOW_VERSION + (git.empty() ? "" : " (" + git + ")");
}

std::string absolute(const std::string& p) {
  std::error_code ec;
  const auto a = std::filesystem::absolute(p, ec);
  return ec ? p : a.lexically_normal().string();
}

// OUTPUT.meta.json beside a results file: what produced it (version, graph,
// input, overrides, every node's parameters as it ran, the run's counts), so
// a result can be traced to its settings. Not for devices or FIFOs.
bool write_meta(const std::string& output, const std::vector<std::string>& argv_sets,
                const std::string& graph_path, const std::string& input,
                const graspflow::Graph& graph, const graspflow::RunReport& report) {
  std::error_code ec;
  if (std::filesystem::exists(output, ec) && !std::filesystem::is_regular_file(output, ec)) return true;
  nlohmann::ordered_json j;
  j["graspflow"] = version_string();
  j["graph"] = absolute(graph_path);
  j["input"] = input.empty() ? nlohmann::ordered_json() : nlohmann::ordered_json(absolute(input));
  j["set"] = argv_sets;
  j["frames"] = report.frames;
  j["outcomes"] = {{"processed", report.processed}, {"gated", report.gated},
                   {"dropped", report.dropped}, {"failed", report.failed}};
  j["threads"] = report.threads;
  j["policy"] = report.policy;
  j["nodes"] = nlohmann::ordered_json::array();
  for (const auto& n : graph.parameters()) {
    nlohmann::ordered_json params = nlohmann::ordered_json::object();
    for (const auto& [name, value] : n.params) params[name] = value;
    j["nodes"].push_back({{"id", n.id}, {"type", n.type}, {"params", params}});
  }
  return graspflow::apps::write_file(output + ".meta.json", j.dump(2) + "\n");
}

// A whole number in [lo, hi] ("abc", "1.5", "-3" rejected with what was wrong).
CLI::Validator whole_number(std::uint64_t lo, std::uint64_t hi = UINT64_MAX) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        if (s.empty() || s.size() > 19 || !std::all_of(s.begin(), s.end(), [](unsigned char c) {
              return std::isdigit(c) != 0;
            }))
          return "'" + s + "' is not a whole number";
        const std::uint64_t v = std::stoull(s);
        if (v < lo || v > hi)
          return hi == UINT64_MAX ? fmt::format("{} is below {}", v, lo)
                                  : fmt::format("{} is outside {}..{}", v, lo, hi);
        return "";
      },
      hi == UINT64_MAX ? fmt::format("INT>={}", lo) : fmt::format("INT in {}..{}", lo, hi));
}

using graspflow::apps::write_file;

constexpr int kOk = 0;
constexpr int kRuntimeFailure = 1;
constexpr int kUsage = 2;

// The one piece of process-wide state: a signal handler may only touch a lock-free atomic.
std::atomic<bool> g_stop_requested{false};
extern "C" void on_signal(int) { g_stop_requested.store(true); }

void print_diagnostics(const std::vector<graspflow::Diagnostic>& diags) {
  for (const auto& d : diags) std::cerr << "error: " << d.format() << "\n";
  std::cerr << diags.size() << (diags.size() == 1 ? " error\n" : " errors\n");
}

struct RunArgs {
  std::string graph;
  std::vector<std::string> sets;
  std::string input, output, profile, trace;
  bool output_given = false;  ///< --output was on the command line (even as '')
  std::int64_t frames = -1;
  int threads = -1;
  int max_in_flight = -1;
  std::string policy;
  bool realtime = false;
  std::vector<std::string> plugins;
  int view_port = -1;  ///< --view [PORT]: serve the live viewer (-1: no viewer)
  std::string view_address = "127.0.0.1";
  double view_fps = 30.0;
  double view_wait = -1;  ///< --view-wait [S]: wait this long for a viewer before the first frame
};

graspflow::LoadOptions load_options(const RunArgs& a) {
  graspflow::LoadOptions options;
  for (const auto& s : a.sets) options.overrides.push_back(graspflow::Override::parse(s));
  if (a.output_given && a.output.empty()) throw std::invalid_argument("--output: an empty path");
  if (!a.output.empty()) options.type_overrides.push_back(graspflow::sinks::jsonl_output(a.output));
  if (!a.input.empty()) {
    std::error_code ec;
    const bool on_disk = std::filesystem::exists(a.input, ec);
    const auto reader = graspflow::reader_for(a.input);
    // Not on disk, it may still name a stream a reader takes (dds:/camera).
    if (!on_disk && !reader) throw std::invalid_argument("--input " + a.input + ": no such file or folder");
    // Results written into the recording being read would overwrite it.
    if (on_disk && !a.output.empty()) {
      const auto in = std::filesystem::weakly_canonical(a.input, ec);
      const auto out = std::filesystem::weakly_canonical(a.output, ec);
      const auto rel = out.lexically_relative(in);
      if (out == in || (!rel.empty() && *rel.begin() != ".."))
        throw std::invalid_argument("--output " + a.output + " is inside the --input recording " + a.input +
                                    "; write the results elsewhere");
    }
    if (!reader)
      throw std::invalid_argument("--input " + a.input +
                                  ": no registered reader accepts this path (readers: the "
                                  "source types marked 'reader' in `graspflow nodes`)");
    options.source_type = *reader;
    options.source_params_yaml = "{path: '" + a.input + "'}";
  }
  if (a.realtime) options.source_params.push_back({"realtime", "true", "--realtime"});
  return options;
}

#ifdef GRASPFLOW_HAVE_VIEWER
using Viewer = graspflow::viewer::LiveViewer;
#else
struct Viewer {};
#endif

// --view: starts the live viewer (and with --view-wait waits for a client).
// Returns kOk, or the exit code when it cannot.
int start_viewer(const RunArgs& a, const graspflow::Graph& graph, std::unique_ptr<Viewer>& out) {
  if (a.view_wait >= 0 && a.view_port < 0) {
    spdlog::error("--view-wait needs --view");
    return kUsage;
  }
  if (a.view_port < 0) return kOk;
#ifdef GRASPFLOW_HAVE_VIEWER
  graspflow::viewer::LiveViewOptions vo;
  vo.address = a.view_address;
  vo.port = a.view_port;
  vo.max_fps = a.view_fps;
  try {
    out = std::make_unique<Viewer>(vo, graph.node_ids());
  } catch (const std::exception& e) {
    spdlog::error("{} (another program on that port? --view 0 takes any free one)", e.what());
    return kRuntimeFailure;
  }
  std::cerr << "viewer: " << out->url() << std::endl;
  if (a.view_wait >= 0) {
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    if (!out->wait_for_subscriber(g_stop_requested, a.view_wait))
      spdlog::warn("no viewer connected within {} s: running without one", a.view_wait);
  }
  return kOk;
#else
  (void)graph;
  (void)out;
  spdlog::error("--view: this build has no live viewer (apt-get install libwebsocketpp-dev, then rebuild)");
  return kUsage;
#endif
}

// Feeds the run's frames and spans to the viewer (none: nothing).
void hook_viewer(Viewer* viewer, graspflow::RunOptions& run) {
#ifdef GRASPFLOW_HAVE_VIEWER
  if (viewer == nullptr) return;
  run.on_frame_values = [viewer](const graspflow::FrameRecord& r, const graspflow::FrameValues& v) {
    viewer->on_frame(r, v);
  };
  auto chained = run.on_span;
  run.on_span = [viewer, chained](const graspflow::TraceSpan& s) {
    if (chained) chained(s);
    viewer->on_span(s);
  };
#else
  (void)viewer;
  (void)run;
#endif
}

int cmd_run(const RunArgs& a) {
  graspflow::LoadOptions options;
  try {
    for (const auto& p : a.plugins) graspflow::load_plugin(p);
    options = load_options(a);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kUsage;
  }
  std::optional<graspflow::Graph> graph;
  try {
    graph.emplace(graspflow::Graph::load(a.graph, options));
  } catch (const graspflow::GraphError& e) {
    print_diagnostics(e.diagnostics());
    return kUsage;
  }
  graspflow::RunOptions run;
  if (a.frames >= 0) run.max_frames = static_cast<std::uint64_t>(a.frames);
  graspflow::ExecutionSettings exec = graph->execution();
  if (a.threads >= 0) exec.threads = a.threads;
  if (a.max_in_flight > 0) exec.max_in_flight = a.max_in_flight;
  if (!a.policy.empty()) exec.policy = a.policy == "latest" ? graspflow::Policy::kLatest
                                                            : graspflow::Policy::kBlock;
  run.execution = exec;
  if (exec.policy == graspflow::Policy::kLatest && !a.realtime && !graph->source_paces_itself())
    spdlog::warn("policy latest without --realtime: the graph's source does not pace itself, so a "
                 "recording or the simulator is read as fast as it can be, the reader outruns "
                 "the graph and most frames are dropped (with one thread nearly all); --realtime "
                 "paces frames as a live camera would");
  run.stop = &g_stop_requested;
  // The trace is streamed into its file as the run goes (memory stays flat
  // over a day), and moved into place when the run ends.
  std::optional<graspflow::TraceFile> trace;
  if (!a.trace.empty()) {
    try {
      trace.emplace(a.trace, *graph);
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
      return kRuntimeFailure;
    }
    run.on_span = trace->on_span();
  }
  std::unique_ptr<Viewer> viewer;
  if (const int rc = start_viewer(a, *graph, viewer); rc != kOk) return rc;
  hook_viewer(viewer.get(), run);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGHUP, on_signal);  // a closed terminal: stop as on Ctrl-C, results flushed
  graspflow::RunReport report;
  try {
    report = graph->run(run);
  } catch (const std::exception& e) {
    spdlog::error("run failed: {}", e.what());
    return kRuntimeFailure;
  }
  if (g_stop_requested.load()) spdlog::warn("interrupted: stopped pulling frames, results flushed");
  std::cout << report.table();
  bool ok = true;
  // Exit 1 when output was lost or nothing could be processed: a run that
  // wrote nothing useful must not look like a success.
  for (const auto& n : report.nodes) {
    if (n.sink && n.failures > 0) {
      spdlog::error("output lost: sink '{}' failed {} time(s) (see the errors above)", n.id, n.failures);
      ok = false;
    }
  }
  if (report.source_gave_up) {
    spdlog::error("the source gave up after too many failures in a row: what came after them was never read");
    ok = false;
  }
  if (report.frames > 0 && report.failed == report.frames) {
    spdlog::error("every frame failed ({} of {}); see the errors above", report.failed, report.frames);
    ok = false;
  }
  if (!a.profile.empty()) ok &= write_file(a.profile, report.json());
  if (trace) {
    try {
      trace->finish();
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
      ok = false;
    }
  }
  if (!a.output.empty()) ok &= write_meta(a.output, a.sets, a.graph, a.input, *graph, report);
  return ok ? kOk : kRuntimeFailure;
}

struct BenchArgs {
  RunArgs run;
  std::vector<int> threads{1, 2};
  int repeat = 5;
  std::string json;
};

// Runs the graph `repeat` times per thread count and reports the median
// frames/s (wall clock, frames / run time), the per-node profile of the median
// run with one thread, and the process's peak memory.
int cmd_bench(const BenchArgs& a) {
  graspflow::LoadOptions options;
  std::optional<graspflow::Graph> graph;
  try {
    for (const auto& p : a.run.plugins) graspflow::load_plugin(p);
    options = load_options(a.run);
    options.without_file_sinks = true;  // writes only where told (--output, --json)
    graph.emplace(graspflow::Graph::load(a.run.graph, options));  // loaded once, run repeat times
  } catch (const graspflow::GraphError& e) {
    print_diagnostics(e.diagnostics());
    return kUsage;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kUsage;
  }
  std::unique_ptr<Viewer> viewer;  // one for every run: a client stays connected
  if (const int rc = start_viewer(a.run, *graph, viewer); rc != kOk) return rc;
  nlohmann::ordered_json out;
  out["graph"] = a.run.graph;
  out["view"] = a.run.view_port >= 0;
  out["input"] = a.run.input;
  out["repeat"] = a.repeat;
  out["runs"] = nlohmann::ordered_json::array();
  std::cout << "threads  frames  frames/s median  min      max      frame latency p50 / p99 (ms)\n";
  std::string profile_table;
  for (int t : a.threads) {
    std::vector<graspflow::RunReport> reports;
    for (int r = 0; r < a.repeat; ++r) {
      try {
        graspflow::Graph& g = *graph;  // each run builds fresh node state
        graspflow::RunOptions run;
        if (a.run.frames >= 0) run.max_frames = static_cast<std::uint64_t>(a.run.frames);
        graspflow::ExecutionSettings exec = g.execution();
        exec.threads = t;
        run.execution = exec;
        run.stop = &g_stop_requested;
        hook_viewer(viewer.get(), run);
        reports.push_back(g.run(run));
      } catch (const std::exception& e) {
        spdlog::error("run failed: {}", e.what());
        return kRuntimeFailure;
      }
      if (g_stop_requested.load()) return kRuntimeFailure;
    }
    std::sort(reports.begin(), reports.end(), [](const auto& x, const auto& y) { return x.fps < y.fps; });
    const graspflow::RunReport& median = reports[reports.size() / 2];
    std::printf("%7d  %6llu  %15.1f  %7.1f  %7.1f  %.3f / %.3f\n", t,
                static_cast<unsigned long long>(median.frames), median.fps, reports.front().fps,
                reports.back().fps, median.frame_latency.p50_ms, median.frame_latency.p99_ms);
    nlohmann::ordered_json row;
    row["threads"] = t;
    row["frames"] = median.frames;
    row["fps_median"] = median.fps;
    row["fps_min"] = reports.front().fps;
    row["fps_max"] = reports.back().fps;
    row["profile"] = nlohmann::json::parse(median.json());
    out["runs"].push_back(row);
    if (profile_table.empty()) profile_table = median.table();
  }
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  const double peak_mb = static_cast<double>(usage.ru_maxrss) / 1024.0;  // Linux: kilobytes
  out["peak_rss_mb"] = peak_mb;
  std::printf("peak memory (max RSS of the process): %.1f MB\n\nper node, median run with %d thread(s):\n",
              peak_mb, a.threads.front());
  std::cout << profile_table;
  if (!a.json.empty() && !write_file(a.json, out.dump(2) + "\n")) return kRuntimeFailure;
  return kOk;
}

int cmd_validate(const std::string& path, const std::vector<std::string>& plugins,
                 const std::vector<std::string>& sets) {
  graspflow::LoadOptions options;
  try {
    for (const auto& p : plugins) graspflow::load_plugin(p);
    for (const auto& s : sets) options.overrides.push_back(graspflow::Override::parse(s));
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kUsage;
  }
  const auto diags = graspflow::Graph::validate(path, options);
  if (!diags.empty()) {
    print_diagnostics(diags);
    return kUsage;
  }
  std::cout << path << ": ok\n";
  return kOk;
}

}  // namespace

int main(int argc, char** argv) {
  graspflow::nodes::builtin_library();
  CLI::App app{"graspflow: context-gated perception graphs on oneTBB"};
  app.set_version_flag("--version", version_string());
  app.require_subcommand(1);
  std::string log_level = "info";
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}));
  bool no_plugins = false;
  app.add_flag("--no-plugins", no_plugins,
               "load no plug-in (a graph's plugins: runs code at load, even under validate): for graphs "
               "from someone else");

  RunArgs run_args;
  auto* run = app.add_subcommand("run", "run a graph file");
  run->add_option("graph", run_args.graph, "graph YAML file")->required();
  run->add_option("--set", run_args.sets, "override a parameter: NODE.PARAM=VALUE (YAML value)");
  run->add_option("--input", run_args.input, "read frames from PATH with a matching reader (a file, a folder, or dds:/NAMESPACE: a ROS 2 camera over DDS)");
  auto* output_option = run->add_option("--output", run_args.output, "write the JSONL result stream here");
  run->add_option("--frames", run_args.frames, "stop after N frames")->check(whole_number(0));
  run->add_option("--profile", run_args.profile, "write the profile as JSON");
  run->add_option("--trace", run_args.trace, "write Chrome trace-event JSON (Perfetto)");
  run->add_option("--threads", run_args.threads, "worker threads (0 = one per core)")
      ->check(whole_number(0, 256));
  run->add_option("--max-in-flight", run_args.max_in_flight, "frames inside the graph at once")
      ->check(whole_number(1, 1024));
  run->add_flag("--realtime", run_args.realtime,
                "pace the source as a live camera: a recording at its timestamps, the simulator "
                "at its frame rate (with --policy latest: drops as live)");
  run->add_option("--policy", run_args.policy, "block or latest")
      ->check(CLI::IsMember({"block", "latest"}));
  run->add_option("--plugin", run_args.plugins, "load a plug-in library before the graph");
  run->add_option("--view", run_args.view_port,
                  "serve the live viewer at http://127.0.0.1:PORT/ (a Foxglove WebSocket server; "
                  "default 8765, 0: any free port); put it after GRAPH")
      ->expected(0, 1)
      ->default_str("8765")
      ->check(whole_number(0, 65535));
  run->add_option("--view-address", run_args.view_address,
                  "the viewer listens on this address (127.0.0.1: this machine only; 0.0.0.0: every interface)");
  run->add_option("--view-wait", run_args.view_wait,
                  "with --view: wait up to S seconds (default 60) for a viewer to connect before the first frame")
      ->expected(0, 1)
      ->default_str("60")
      ->check(CLI::Range(0.0, 86400.0));
  run->add_option("--view-fps", run_args.view_fps, "overlay images per second the viewer sends at most")
      ->check(CLI::Range(0.1, 1000.0));
  run->add_option("--log-level", log_level, "trace, debug, info, warn, error, off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}));

  std::string validate_path;
  std::vector<std::string> validate_plugins;
  auto* validate = app.add_subcommand("validate", "check a graph file; report every error");
  validate->add_option("graph", validate_path, "graph YAML file")->required();
  validate->add_option("--plugin", validate_plugins, "load a plug-in library first");
  std::vector<std::string> validate_sets;
  validate->add_option("--set", validate_sets, "check with a parameter overridden: NODE.PARAM=VALUE");

  std::string node_type;
  std::vector<std::string> nodes_plugins;
  auto* devices = app.add_subcommand("devices", "list the depth cameras connected (live sources)");
  auto* nodes = app.add_subcommand("nodes", "document the registered node types and mode rules");
  nodes->add_option("type", node_type, "only this type");
  nodes->add_option("--plugin", nodes_plugins, "load a plug-in library first");

  std::string dot_path;
  auto* dot = app.add_subcommand("dot", "print the graph as Graphviz text");
  dot->add_option("graph", dot_path, "graph YAML file")->required();

  graspflow::sources::RecordOptions rec;
  int rec_frames = -1;
  std::uint64_t rec_seed = 1;
  bool rec_clean = false;
  auto* record = app.add_subcommand(
      "record", "write a simulated sequence (TUM layout + groundtruth.jsonl)");
  record->add_option("scene", rec.scene, "scene YAML file (configs/scenes/)")->required();
  record->add_option("--out", rec.out_dir, "output folder (new or empty; see --overwrite)")->required();
  record->add_flag("--overwrite", rec.overwrite,
                   "replace an existing recording in --out (the new one is written beside it and moved in "
                   "when whole)");
  record->add_option("--frames", rec_frames, "frames (default: the scene's)")
      ->check(whole_number(1));
  record->add_option("--seed", rec_seed, "noise / tremor / IMU seed")->check(whole_number(0));
  record->add_option("--camera", rec.camera, "camera YAML (default: the scene's)");
  record->add_flag("--no-noise", rec_clean, "ideal depth: no ToF noise or invalid pixels");
  record->add_option("--every", rec.every, "keep every n-th frame (same trajectory, rate / n)")
      ->check(whole_number(1, 1000));
  record->add_option("--then", rec.then, "record this scene next in the same sequence (repeatable): "
                                          "the true mode changes between them");
  record->add_option("--format", rec.format,
                     "tum (the TUM layout), fakenect (a libfreenect replay dump of a 640x480 "
                     "Kinect v1, for freenect_source: --camera configs/cameras/kinect_v1.yaml) or "
                     "realsense (recording.bag, a RealSense .bag for realsense_bag_source)")
      ->check(CLI::IsMember({"tum", "fakenect", "realsense"}))
      ->capture_default_str();

  BenchArgs bench_args;
  auto* bench = app.add_subcommand("bench", "frames/s of a graph with 1 and 2 threads, per-node latency, peak memory");
  bench->add_option("graph", bench_args.run.graph, "graph YAML file")->required();
  bench->add_option("--set", bench_args.run.sets, "override a parameter: NODE.PARAM=VALUE");
  bench->add_option("--input", bench_args.run.input, "read frames from PATH with a matching reader (a file, a folder, or dds:/NAMESPACE: a ROS 2 camera over DDS)");
  bench->add_option("--frames", bench_args.run.frames, "frames per run")->check(whole_number(0));
  bench->add_option("--threads", bench_args.threads, "thread counts to compare")
      ->delimiter(',')
      ->check(whole_number(1, 256))
      ->capture_default_str();
  bench->add_option("--repeat", bench_args.repeat, "runs per thread count (median reported)")
      ->check(whole_number(1, 1000))
      ->capture_default_str();
  bench->add_option("--json", bench_args.json, "write every figure as JSON");
  bench->add_option("--plugin", bench_args.run.plugins, "load a plug-in library before the graph");
  bench->add_option("--view", bench_args.run.view_port,
                    "with the live viewer on PORT (0: any free one): its cost, with a client connected")
      ->expected(0, 1)
      ->default_str("8765")
      ->check(whole_number(0, 65535));
  bench->add_option("--view-wait", bench_args.run.view_wait, "wait up to S s for a viewer before the first run")
      ->expected(0, 1)
      ->default_str("60")
      ->check(CLI::Range(0.0, 86400.0));

  graspflow::apps::EvalArgs eval_args;
  auto* eval = app.add_subcommand(
      "eval", "run a graph over sequences with ground truth; mode confusion, recall, grasp errors");
  eval->add_option("graph", eval_args.graph, "graph YAML file (default: the suite's)");
  eval->add_option("--input", eval_args.inputs, "a recorded sequence with groundtruth.jsonl (repeatable)");
  eval->add_option("--suite", eval_args.suite, "an evaluation suite (configs/eval/*.yaml): records and evaluates");
  eval->add_option("--report", eval_args.report_dir, "write report.json and report.md here");
  eval->add_option("--work", eval_args.work_dir,
                  "where a suite's sequences are recorded (kept); default: a temporary folder, removed after")
      ->capture_default_str();
  eval->add_option("--set", eval_args.sets, "override a parameter: NODE.PARAM=VALUE (every sequence)");
  eval->add_option("--objects", eval_args.objects_ref, "node/port of the Objects result")
      ->capture_default_str();
  eval->add_option("--truth", eval_args.truth_ref, "node/port of the GroundTruth")->capture_default_str();
  eval->add_option("--match-radius", eval_args.match_radius, "object match radius (m)")
      ->capture_default_str();
  eval->add_option("--object-range", eval_args.object_range,
                   "grade objects within this distance of the camera (m; 0 = all): farther ground truth "
                   "and detections count neither way")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  eval->add_flag("--check", eval_args.check, "exit 1 when a suite's 'expect' figures are not reached");
  eval->add_option("--plugin", eval_args.plugins, "load a plug-in library before the graph");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kOk : kUsage;
  }
  // The log goes to stderr, so that stdout carries only what a command prints
  // (a table, results with --output /dev/stdout) and can be piped.
  run_args.output_given = output_option->count() > 0;
  if (no_plugins) graspflow::set_plugins_allowed(false);
  spdlog::set_default_logger(spdlog::stderr_color_mt("graspflow"));
  spdlog::set_level(spdlog::level::from_str(log_level));
  // A closed pipe (`graspflow run ... | head -1`) makes writes fail with EPIPE
  // instead of killing the process, so files are still flushed and the exit
  // code says what was lost.
  std::signal(SIGPIPE, SIG_IGN);

  if (*run) return cmd_run(run_args);
  if (*validate) return cmd_validate(validate_path, validate_plugins, validate_sets);
  if (*eval) return graspflow::apps::cmd_eval(eval_args);
  if (*bench) return cmd_bench(bench_args);
  if (*devices) {
    // Every camera library of the build, each asked on its own: one that
    // cannot start does not hide the cameras of another.
    int status = kOk;
    std::size_t found = 0, libraries = 0;
    auto list = [&](const char* what, auto lister) {
      ++libraries;
      try {
        for (const auto& d : lister()) {
          std::cout << d << "\n";
          ++found;
        }
      } catch (const std::exception& e) {
        std::cerr << "error: " << what << ": " << e.what() << "\n";
        status = kRuntimeFailure;
      }
    };
#ifdef GRASPFLOW_HAVE_FREENECT
    list("libfreenect", graspflow::sources::freenect_devices);
#endif
#ifdef GRASPFLOW_HAVE_OPENNI2
    list("OpenNI2", graspflow::sources::openni2_devices);
#endif
    if (libraries == 0)
      std::cout << "no live camera support in this build (neither libfreenect-dev nor libopenni2-dev was found)\n";
    else if (found == 0 && status == kOk)
      std::cout << "no camera connected (libfreenect: Kinect v1; OpenNI2: PrimeSense, Xtion, Astra)\n";
    return status;
  }
  if (*nodes) {
    try {
      for (const auto& p : nodes_plugins) graspflow::load_plugin(p);
      std::cout << graspflow::describe_node_types(node_type);
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return kUsage;
    }
    return kOk;
  }
  if (*record) {
    if (rec_frames > 0) rec.frames = rec_frames;
    rec.seed = rec_seed;
    rec.noise = !rec_clean;
    try {
      const int n = graspflow::sources::record_sequence(rec);
      std::cout << "wrote " << n << " frames to " << rec.out_dir << "\n";
    } catch (const graspflow::ConfigError& e) {  // a bad scene or camera file, an occupied --out
      std::cerr << "error: " << e.what() << "\n";
      return kUsage;
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << "\n";
      return kRuntimeFailure;
    }
    return kOk;
  }
  if (*dot) {
    try {
      std::cout << graspflow::Graph::load(dot_path).dot();
    } catch (const graspflow::GraphError& e) {
      print_diagnostics(e.diagnostics());
      return kUsage;
    }
    return kOk;
  }
  return kUsage;
}
