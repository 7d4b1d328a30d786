// Soak: the paper graph on the live simulator for N frames, resident memory
// at checkpoints, with and without a streamed trace. A wearable runs all day;
// memory must not grow with the run's length.
//
//   build/bench/soak_bench [--frames 100000] [--json FILE]
//
// Results go to a temporary folder (the JSONL stream and, for the second run,
// the trace), removed at the end. Prints one row per checkpoint: frames, RSS
// (MB) without and with the trace.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <nlohmann/json.hpp>

#include "builtin/builtin.h"
#include "graspflow/graph.h"
#include "graspflow/output_file.h"
#include "graspflow/trace_file.h"

namespace {

namespace fs = std::filesystem;

// Resident set size now (not the peak), from /proc/self/statm.
double rss_mb() {
  std::ifstream in("/proc/self/statm");
  long pages = 0, resident = 0;
  in >> pages >> resident;
  return static_cast<double>(resident) * static_cast<double>(sysconf(_SC_PAGESIZE)) / (1024.0 * 1024.0);
}

std::vector<std::uint64_t> checkpoints(std::uint64_t frames) {
  std::vector<std::uint64_t> out;
  for (std::uint64_t c : {1000ULL, 2000ULL, 5000ULL, 10000ULL, 20000ULL, 50000ULL, 100000ULL,
                          200000ULL, 500000ULL, 1000000ULL})
    if (c <= frames) out.push_back(c);
  if (out.empty() || out.back() != frames) out.push_back(frames);
  return out;
}

// One run of `frames`; RSS at each checkpoint.
std::vector<double> soak(std::uint64_t frames, const fs::path& work, bool trace) {
  graspflow::LoadOptions load;
  load.overrides = {graspflow::Override::parse("results.path=" + (work / "r.jsonl").string()),
                    graspflow::Override::parse("overlay.dir=" + (work / "overlay").string()),
                    graspflow::Override::parse("overlay.every=1000000000"),
                    graspflow::Override::parse("source.frames=" + std::to_string(frames))};
  graspflow::Graph graph =
      graspflow::Graph::load(std::string(GRASPFLOW_SOURCE_DIR) + "/graphs/paper.yaml", load);
  const std::vector<std::uint64_t> at = checkpoints(frames);
  std::vector<double> rss;
  graspflow::RunOptions options;
  options.max_frames = frames;
  std::uint64_t seen = 0;
  options.on_frame = [&](const graspflow::FrameRecord&) {
    ++seen;
    if (rss.size() < at.size() && seen == at[rss.size()]) rss.push_back(rss_mb());
  };
  std::optional<graspflow::TraceFile> trace_file;
  if (trace) {
    trace_file.emplace((work / "trace.json").string(), graph);
    options.on_span = trace_file->on_span();
  }
  graph.run(options);
  if (trace_file) trace_file->finish();
  return rss;
}

}  // namespace

int main(int argc, char** argv) {
  (void)graspflow::nodes::builtin_library();
  spdlog::set_level(spdlog::level::warn);  // the console sink's status lines
  std::uint64_t frames = 100000;
  std::string json_path;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--frames" && i + 1 < argc) {
      frames = std::strtoull(argv[++i], nullptr, 10);
    } else if (a == "--json" && i + 1 < argc) {
      json_path = argv[++i];
    } else {
      std::cerr << "usage: soak_bench [--frames N] [--json FILE]\n";
      return 2;
    }
  }
  if (frames < 1000) {
    std::cerr << "soak_bench: --frames must be at least 1000\n";
    return 2;
  }
  const fs::path work = fs::temp_directory_path() / ("graspflow_soak_" + std::to_string(getpid()));
  fs::create_directories(work);
  int code = 0;
  try {
    const std::vector<std::uint64_t> at = checkpoints(frames);
    const std::vector<double> plain = soak(frames, work, false);
    const std::vector<double> traced = soak(frames, work, true);
    nlohmann::json j;
    j["graph"] = "graphs/paper.yaml (live simulator, table_objects)";
    j["checkpoints"] = nlohmann::json::array();
    std::cout << fmt::format("{:>10} {:>14} {:>20}\n", "frames", "RSS MB", "RSS MB with --trace");
    for (std::size_t i = 0; i < at.size() && i < plain.size() && i < traced.size(); ++i) {
      std::cout << fmt::format("{:>10} {:>14.1f} {:>20.1f}\n", at[i], plain[i], traced[i]);
      j["checkpoints"].push_back({{"frames", at[i]}, {"rss_mb", plain[i]}, {"rss_mb_trace", traced[i]}});
    }
    if (!plain.empty() && !traced.empty()) {
      std::cout << fmt::format("growth from {} to {} frames: {:.1f} MB, {:.1f} MB with --trace\n",
                               at.front(), at[plain.size() - 1], plain.back() - plain.front(),
                               traced.back() - traced.front());
      j["growth_mb"] = plain.back() - plain.front();
      j["growth_mb_trace"] = traced.back() - traced.front();
    }
    if (!json_path.empty()) {
      graspflow::OutputFile out(json_path);
      out.write(j.dump(2) + "\n");
      out.commit();
    }
  } catch (const std::exception& e) {
    std::cerr << "soak_bench: " << e.what() << "\n";
    code = 1;
  }
  fs::remove_all(work);
  return code;
}
