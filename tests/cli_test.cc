// The `graspflow` command line: subcommands, files written, exit codes.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <nlohmann/json.hpp>

#include "support/temp_path.h"
#include "support/command.h"

namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using graspflow::test::CommandResult;
using graspflow::test::run_command;
using graspflow::test::temp_path;
namespace fs = std::filesystem;

struct Result {
  int code = -1;
  std::string out;  // stdout and stderr
};

// Every command runs in a scratch folder of its own: a graph's relative
// outputs (graphs/demo.yaml writes out/demo.jsonl) land there, not in the
// build tree.
Result cli(const std::string& args) {
  static const fs::path cwd = [] {
    const auto d = temp_path("graspflow_cli_cwd");
    fs::create_directories(d);
    return d;
  }();
  const CommandResult c = run_command("cd '" + cwd.string() + "' && " + std::string(GRASPFLOW_CLI) + " " + args);
  return {c.exit_code, c.output};
}

fs::path temp_dir(const std::string& name) { return graspflow::test::fresh_temp_dir("graspflow_cli_" + name); }

const std::string kDemo = std::string(GRASPFLOW_SOURCE_DIR) + "/graphs/demo.yaml";
const std::string kPaperGraph = std::string(GRASPFLOW_SOURCE_DIR) + "/graphs/paper.yaml";

// --realtime replays a recording at its timestamps; the wait for a frame's
// time is the camera's period, not work: neither the frame's latency nor the
// source's time counts it (Context::arrived). Frames half a second apart:
// before, every latency after the first was >= 0.5 s.
TEST(Cli, RealtimePacingIsNotCountedAsLatency) {
  const auto dir = temp_dir("paced");
  const fs::path seq = dir / "seq";
  fs::copy(std::string(GRASPFLOW_TEST_DATA_DIR) + "/tum_table3", seq, fs::copy_options::recursive);
  {
    std::ofstream depth(seq / "depth.txt");
    depth << "0.0 depth/000000.png\n0.5 depth/000001.png\n1.0 depth/000002.png\n";
    std::ofstream accel(seq / "accelerometer.txt");
    accel << "0.0 0 -9.81 0\n0.5 0 -9.81 0\n1.0 0 -9.81 0\n";
  }
  fs::remove(seq / "groundtruth.jsonl");
  const fs::path profile = dir / "profile.json";
  const auto r = cli("--log-level warn run " + kPaperGraph + " --input " + seq.string() + " --realtime --profile " +
                     profile.string() + " --set overlay.enabled=false --set results.enabled=false");
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(profile);
  const auto j = nlohmann::json::parse(in);
  EXPECT_GE(j["wall_s"].get<double>(), 1.0);  // paced: the last frame is due at 1 s
  EXPECT_LT(j["frame_latency"]["max_ms"].get<double>(), 400.0);
  for (const auto& n : j["nodes"]) {
    if (n["id"] == "source") {
      EXPECT_LT(n["latency"]["max_ms"].get<double>(), 400.0);
    }
  }
}

TEST(Cli, RunWritesResultsProfileAndTrace) {
  const auto dir = temp_dir("run");
  const auto r = cli("run " + kDemo + " --frames 120 --output " + (dir / "r.jsonl").string() +
                     " --profile " + (dir / "p.json").string() + " --trace " +
                     (dir / "t.json").string() + " --set source.seed=3 --log-level warn");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("frames 120"));
  EXPECT_THAT(r.out, HasSubstr("high/analyse"));
  std::ifstream jsonl(dir / "r.jsonl");
  std::string line;
  std::uint64_t frame = 0;
  while (std::getline(jsonl, line)) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j["frame"], frame++);
    for (const char* key : {"stamp", "mode", "outcome", "confidence", "plane", "objects",
                            "target", "latency_ms"})
      EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(frame, 120u);
  std::ifstream profile(dir / "p.json");
  const auto p = nlohmann::json::parse(profile);
  EXPECT_EQ(p["frames"], 120);
  EXPECT_EQ(p["modes"].size(), 3u);
  std::ifstream trace(dir / "t.json");
  const auto t = nlohmann::json::parse(trace);
  EXPECT_GT(t["traceEvents"].size(), 120u);
  // --profile and --trace create their folder like --output; one that cannot
  // be written says why, exits 1, and an existing file there is left whole.
  const auto nested = cli("run " + kDemo + " --frames 5 --profile " + (dir / "a" / "b" / "p.json").string() +
                          " --log-level warn");
  EXPECT_EQ(nested.code, 0) << nested.out;
  EXPECT_TRUE(fs::exists(dir / "a" / "b" / "p.json"));
  fs::create_directories(dir / "folder.json");
  const auto folder = cli("run " + kDemo + " --frames 5 --trace " + (dir / "folder.json").string() + " --log-level warn");
  EXPECT_EQ(folder.code, 1);
  EXPECT_THAT(folder.out, HasSubstr("it is a folder"));
  const auto full = cli("run " + kDemo + " --frames 5 --profile /dev/full --log-level warn");
  EXPECT_EQ(full.code, 1);
  EXPECT_THAT(full.out, HasSubstr("cannot write /dev/full: No space left on device"));
  EXPECT_TRUE(fs::is_character_file("/dev/full"));
}

// Exit 1 when output is lost or every frame failed; a device or /dev/stdout
// as --output is written in place, never replaced by a renamed file.
TEST(Cli, ExitCodesTellLostOutputAndRunsWhereEveryFrameFailed) {
  ASSERT_TRUE(fs::is_character_file("/dev/full"));
  const auto full = cli("run " + kDemo + " --frames 20 --output /dev/full --log-level warn");
  EXPECT_EQ(full.code, 1) << full.out;
  EXPECT_THAT(full.out, HasSubstr("output lost"));
  EXPECT_TRUE(fs::is_character_file("/dev/full")) << "the run replaced /dev/full";
  const auto out = cli("run " + kDemo + " --frames 3 --output /dev/stdout --log-level warn");
  EXPECT_EQ(out.code, 0) << out.out;
  EXPECT_THAT(out.out, HasSubstr("{\"frame\":2,"));
  EXPECT_TRUE(fs::is_character_file("/dev/full"));
  // A recording whose every depth image is garbage: each frame fails alone,
  // and the run as a whole is a failure.
  const auto dir = temp_dir("all_failed");
  ASSERT_EQ(cli("record " GRASPFLOW_SOURCE_DIR "/configs/scenes/table_objects.yaml --out " + (dir / "rec").string() +
                " --frames 7")
                .code,
            0);
  for (const auto& e : fs::directory_iterator(dir / "rec" / "depth")) std::ofstream(e.path()) << "not a png";
  const auto failed = cli("run " GRASPFLOW_SOURCE_DIR "/graphs/paper.yaml --input " + (dir / "rec").string() +
                          " --output " + (dir / "r.jsonl").string() + " --set overlay.every=1000 --log-level warn");
  EXPECT_EQ(failed.code, 1) << failed.out;
  EXPECT_THAT(failed.out, HasSubstr("every frame failed (7 of 7)"));
  // ... and the errors it points to are above it: the first five frames',
  // each with its node and reason, then a word that the rest are counted.
  EXPECT_THAT(failed.out, HasSubstr("frame 0: node 'source' failed:"));
  EXPECT_THAT(failed.out, HasSubstr("frame 4: node 'source' failed:"));
  EXPECT_THAT(failed.out, Not(HasSubstr("frame 5: node 'source' failed:")));
  EXPECT_THAT(failed.out, HasSubstr("further frame failures are counted, not logged"));
  EXPECT_LT(failed.out.find("frame 4: node 'source' failed:"), failed.out.find("every frame failed"));
  std::ifstream lines(dir / "r.jsonl");
  int n = 0;
  for (std::string line; std::getline(lines, line);) {
    EXPECT_THAT(line, HasSubstr("\"outcome\":\"failed\""));
    ++n;
  }
  EXPECT_EQ(n, 7);  // the results of the failed frames are still written
  // A source that fails 1000 times in a row is given up on, with 30 good
  // frames behind the failures never read: exit 1, though some frames were good.
  std::string fails = "[";
  for (int i = 5; i < 1005; ++i) fails += std::to_string(i) + (i + 1 < 1005 ? "," : "]");
  std::ofstream(dir / "giveup.yaml") << "nodes:\n  - {id: source, type: scalar_source, params: {count: 1035, "
                                        "fail_frames: " << fails << "}}\n";
  const auto gaveup = cli("run " + (dir / "giveup.yaml").string() + " --log-level warn");
  EXPECT_EQ(gaveup.code, 1) << gaveup.out;
  EXPECT_THAT(gaveup.out, HasSubstr("the source gave up"));
}

// Options that would silently write the wrong thing are usage errors (exit 2),
// and nothing is written.
TEST(Cli, OutputThatWouldGoWrongIsRefused) {
  const auto dir = temp_dir("refused");
  const auto empty = cli("run " + kDemo + " --output ''");
  EXPECT_EQ(empty.code, 2);
  EXPECT_THAT(empty.out, HasSubstr("--output: an empty path"));
  const auto missing = cli("run " + kDemo + " --input /no/such/recording");
  EXPECT_EQ(missing.code, 2);
  EXPECT_THAT(missing.out, HasSubstr("--input /no/such/recording: no such file or folder"));
  // Into the recording being read: its depth.txt would be overwritten.
  ASSERT_EQ(cli("record " GRASPFLOW_SOURCE_DIR "/configs/scenes/table_objects.yaml --out " + (dir / "rec").string() +
                " --frames 2")
                .code,
            0);
  const auto before = fs::file_size(dir / "rec" / "depth.txt");
  const auto into = cli("run " GRASPFLOW_SOURCE_DIR "/graphs/paper.yaml --input " + (dir / "rec").string() +
                        " --output " + (dir / "rec" / "depth.txt").string());
  EXPECT_EQ(into.code, 2);
  EXPECT_THAT(into.out, HasSubstr("is inside the --input recording"));
  EXPECT_EQ(fs::file_size(dir / "rec" / "depth.txt"), before);
  // Recording over a recording: refused (exit 2, nothing touched) unless
  // --overwrite, which replaces it whole; no partial folder is left behind.
  std::ifstream first_index(dir / "rec" / "depth.txt");
  const std::string first((std::istreambuf_iterator<char>(first_index)), std::istreambuf_iterator<char>());
  const std::string again = "record " GRASPFLOW_SOURCE_DIR "/configs/scenes/table_objects.yaml --out " +
                            (dir / "rec").string() + " --frames 3";
  const auto occupied = cli(again);
  EXPECT_EQ(occupied.code, 2) << occupied.out;
  EXPECT_THAT(occupied.out, HasSubstr("exists and is not empty; record into a new folder, or --overwrite"));
  std::ifstream kept(dir / "rec" / "depth.txt");
  EXPECT_EQ(std::string((std::istreambuf_iterator<char>(kept)), std::istreambuf_iterator<char>()), first);
  const auto through_file = cli("record " GRASPFLOW_SOURCE_DIR "/configs/scenes/table_objects.yaml --out " +
                                 (dir / "rec" / "depth.txt" / "x").string() + " --frames 3");
  EXPECT_EQ(through_file.code, 2) << through_file.out;
  EXPECT_THAT(through_file.out, HasSubstr("is not a folder"));
  const auto replaced = cli(again + " --overwrite");
  EXPECT_EQ(replaced.code, 0) << replaced.out;
  int pngs = 0;
  for (const auto& e : fs::directory_iterator(dir / "rec" / "depth")) pngs += e.path().extension() == ".png";
  EXPECT_EQ(pngs, 3);
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".partial"), std::string::npos) << e.path();
  // Two result sinks and one --output: their lines would interleave in one file.
  std::ofstream(dir / "two.yaml") << "nodes:\n  - {id: source, type: scalar_source, params: {count: 3}}\n"
                                     "  - {id: a, type: jsonl_sink, inputs: {value: source/value}, params: {path: "
                                  << (dir / "a.jsonl").string()
                                  << "}}\n  - {id: b, type: jsonl_sink, inputs: {value: source/value}, params: {path: "
                                  << (dir / "b.jsonl").string() << "}}\n";
  const auto two = cli("run " + (dir / "two.yaml").string() + " --output " + (dir / "r.jsonl").string());
  EXPECT_EQ(two.code, 2) << two.out;
  EXPECT_THAT(two.out, HasSubstr("--output would send 2 jsonl_sink nodes (a, b) to one file"));
  EXPECT_FALSE(fs::exists(dir / "r.jsonl"));
  EXPECT_EQ(cli("run " + (dir / "two.yaml").string()).code, 0);  // each to its own file
  EXPECT_TRUE(fs::exists(dir / "a.jsonl"));
  EXPECT_TRUE(fs::exists(dir / "b.jsonl"));
  // --output and a --set of the same sink's path: one of them would be ignored.
  std::ofstream(dir / "one.yaml") << "nodes:\n  - {id: source, type: scalar_source, params: {count: 3}}\n"
                                     "  - {id: b, type: jsonl_sink, inputs: {value: source/value}}\n";
  const auto both = cli("run " + (dir / "one.yaml").string() + " --output " +
                        (dir / "o1.jsonl").string() + " --set b.path=" + (dir / "o2.jsonl").string());
  EXPECT_EQ(both.code, 2) << both.out;
  EXPECT_THAT(both.out, HasSubstr("--output also sets 'path' of node 'b': give one of them"));
  EXPECT_FALSE(fs::exists(dir / "o1.jsonl"));
  EXPECT_FALSE(fs::exists(dir / "o2.jsonl"));
}

// A file in the working directory that shadows a shipped one of the same
// relative name is used, and the log says so.
TEST(Cli, AWorkingDirectoryFileThatShadowsAShippedOneIsNamed) {
  const auto dir = temp_dir("shadow");
  fs::create_directories(dir / "configs" / "scenes");
  std::ifstream in(GRASPFLOW_SOURCE_DIR "/configs/scenes/door_knob.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto at = text.find("../cameras/");
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 11, GRASPFLOW_SOURCE_DIR "/configs/cameras/");
  std::ofstream(dir / "configs" / "scenes" / "table_objects.yaml") << text;
  // (The overlay sink writes out/overlay relative to the working directory: here, the temp dir.)
  const CommandResult r = run_command("cd " + dir.string() + " && " + GRASPFLOW_CLI + " run " GRASPFLOW_SOURCE_DIR
                                      "/graphs/paper.yaml --frames 1 --output " + (dir / "r2.jsonl").string() +
                                      " --set overlay.every=1000");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("configs/scenes/table_objects.yaml: using the file in the working directory"));
  std::ifstream res(dir / "r2.jsonl");
  std::string line;
  ASSERT_TRUE(std::getline(res, line));
  EXPECT_THAT(line, HasSubstr("\"mode\":\"doorknob\""));  // the shadowing scene (a door) was used
}

TEST(Cli, ValidateReportsEveryErrorAndExits2) {
  const auto dir = temp_dir("validate");
  std::ofstream(dir / "bad.yaml") << "nodes:\n"
                                     "  - {id: source, type: scalar_source, params: {count: -1}}\n"
                                     "  - {id: s, type: scael, inputs: {in: source/value}}\n";
  const auto r = cli("validate " + (dir / "bad.yaml").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("bad.yaml:2:"));
  EXPECT_THAT(r.out, HasSubstr("bad.yaml:3:"));
  EXPECT_THAT(r.out, HasSubstr("2 errors"));
  const auto ok = cli("validate " + kDemo);
  EXPECT_EQ(ok.code, 0) << ok.out;
  // --set is checked as run would apply it.
  EXPECT_EQ(cli("validate " + kPaperGraph + " --set plane.threshold=0.01").code, 0);
  const auto typo = cli("validate " + kPaperGraph + " --set plane.treshold=0.01");
  EXPECT_EQ(typo.code, 2);
  EXPECT_THAT(typo.out, HasSubstr("treshold"));
  const auto type = cli("validate " + kPaperGraph + " --set plane.threshold=abc");
  EXPECT_EQ(type.code, 2);
  EXPECT_THAT(type.out, HasSubstr("threshold"));
  EXPECT_EQ(cli("validate " + kPaperGraph + " --set nosuch.x=1").code, 2);
  EXPECT_EQ(cli("validate " + kPaperGraph + " --set malformed").code, 2);
}

TEST(Cli, RunOfAnInvalidGraphExits2) {
  EXPECT_EQ(cli("run /no/such/graph.yaml").code, 2);
  EXPECT_EQ(cli("run " + kDemo + " --set nosuch.x=1").code, 2);
  EXPECT_EQ(cli("run " + kDemo + " --set malformed").code, 2);
  // An existing file no reader accepts (a missing one: OutputThatWouldGoWrongIsRefused).
  const auto dir = temp_dir("no_reader");
  std::ofstream(dir / "this.xyz") << "data";
  const auto r = cli("run " + kDemo + " --input " + (dir / "this.xyz").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("no registered reader"));
}

TEST(Cli, BenchReportsFramesPerSecondPerThreadCount) {
  const auto dir = temp_dir("bench");
  const auto r = cli("--log-level warn bench " + kDemo + " --frames 50 --repeat 3 --threads 1,2 --json " +
                     (dir / "b.json").string() + " --set results.path=" + (dir / "r.jsonl").string());
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("peak memory"));
  std::ifstream in(dir / "b.json");
  const auto j = nlohmann::json::parse(in);
  ASSERT_EQ(j["runs"].size(), 2u);
  EXPECT_EQ(j["runs"][0]["threads"].get<int>(), 1);
  EXPECT_EQ(j["runs"][1]["threads"].get<int>(), 2);
  for (const auto& run : j["runs"]) {
    EXPECT_EQ(run["frames"].get<int>(), 50);
    EXPECT_GT(run["fps_median"].get<double>(), 0);
    EXPECT_LE(run["fps_min"].get<double>(), run["fps_median"].get<double>());
    EXPECT_LE(run["fps_median"].get<double>(), run["fps_max"].get<double>());
  }
  EXPECT_GT(j["peak_rss_mb"].get<double>(), 1.0);
  EXPECT_EQ(cli("bench " + (dir / "missing.yaml").string()).code, 2);
  EXPECT_EQ(cli("bench " + kDemo + " --threads 0").code, 2);
}

TEST(Cli, BadUsageExits2) {
  EXPECT_EQ(cli("").code, 2);
  EXPECT_EQ(cli("frobnicate").code, 2);
  EXPECT_EQ(cli("run " + kDemo + " --frames -3").code, 2);
  // A number that is not one says so (not a 309-digit range).
  for (const char* bad : {"abc", "1.5", "-3"}) {
    const auto r = cli("run " + kDemo + " --frames " + bad);
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_THAT(r.out, HasSubstr(std::string("--frames: '") + bad + "' is not a whole number"));
    EXPECT_LT(r.out.size(), 300u) << r.out;
  }
  const auto r = cli("run " + kDemo + " --threads 300");
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("--threads: 300 is outside 0..256"));
}

TEST(Cli, DeepNestingFoldersDevicesAndHugeFilesAreNamedNotReadForever) {
  const auto dir = temp_dir("nesting");
  std::ofstream(dir / "deep.yaml") << "nodes: " << std::string(100000, '[') << "\n";
  auto r = cli("validate " + (dir / "deep.yaml").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("deep.yaml:1:108: '[' and '{' nest more than 100 deep"));
  // Quoted brackets and comments do not count; 100 levels are fine for YAML.
  std::ofstream(dir / "quoted.yaml") << "# " << std::string(200, '[') << "\nname: '"
                                     << std::string(200, '{') << "'\nnodes: []\n";
  r = cli("validate " + (dir / "quoted.yaml").string());
  EXPECT_THAT(r.out, Not(HasSubstr("nest more than")));
  r = cli("validate " + dir.string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("cannot read: it is a folder"));
  // A module that is a device would be read forever.
  std::ofstream(dir / "zero.yaml") << "nodes:\n  - {id: source, type: scalar_source}\n"
                                      "  - {id: m, module: /dev/zero}\n";
  r = cli("validate " + (dir / "zero.yaml").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("/dev/zero: node 'm': cannot read: not a regular file"));
  // Nor is a 17 MB file a graph.
  std::ofstream(dir / "huge.yaml") << "# " << std::string(17u << 20, 'x') << "\n";
  r = cli("validate " + (dir / "huge.yaml").string());
  EXPECT_EQ(r.code, 2);
  EXPECT_THAT(r.out, HasSubstr("more than a YAML file's limit of 16 MB"));
}

TEST(Cli, RealtimePacesTheSourceWhateverItIsCalled) {
  const auto dir = temp_dir("realtime");
  // 30 frames at 100 Hz: 0.29 s paced, a few ms as fast as possible.
  std::ofstream(dir / "g.yaml") << "execution: {threads: 1}\nnodes:\n"
                                   "  - {id: camera, type: scalar_source, params: {count: 30, frame_hz: 100}}\n";
  const std::string profile = (dir / "p.json").string();
  auto wall = [&](const std::string& extra) {
    const auto r = cli("run " + (dir / "g.yaml").string() + " --profile " + profile + extra);
    EXPECT_EQ(r.code, 0) << r.out;
    std::ifstream in(profile);
    return nlohmann::json::parse(in)["wall_s"].get<double>();
  };
  EXPECT_GE(wall(" --realtime"), 0.27);
  EXPECT_LT(wall(""), 0.2);
  // latest without pacing: said, not silently starved.
  const auto r = cli("run " + (dir / "g.yaml").string() + " --policy latest");
  EXPECT_THAT(r.out, HasSubstr("policy latest without --realtime"));
  // A source paced by its own parameters (or a live camera) needs no --realtime.
  std::ofstream(dir / "paced.yaml") << "execution: {threads: 1}\nnodes:\n"
                                       "  - {id: camera, type: scalar_source, params: {count: 30, frame_hz: 100, "
                                       "realtime: true}}\n";
  const auto paced = cli("run " + (dir / "paced.yaml").string() + " --policy latest");
  EXPECT_EQ(paced.code, 0) << paced.out;
  EXPECT_THAT(paced.out, Not(HasSubstr("without --realtime")));
  EXPECT_THAT(cli("run " + (dir / "g.yaml").string() + " --policy latest --realtime").out,
              Not(HasSubstr("without --realtime")));
  // A source that cannot be paced says so, naming the option.
  const auto pcd = cli("run " + kDemo + " --input " + std::string(GRASPFLOW_SOURCE_DIR) +
                       "/tests/data/real/milk_cartoon_all_small_clorox.pcd --realtime");
  EXPECT_EQ(pcd.code, 2);
  EXPECT_THAT(pcd.out, HasSubstr("--realtime"));
  EXPECT_THAT(pcd.out, HasSubstr("realtime"));
}

TEST(Cli, ConsoleRatesCountFromTheRunStartAndDropsAreNotAMode) {
  const auto dir = temp_dir("console");
  // One frame that takes 50 ms: about 20 fps, not thousands.
  std::ofstream(dir / "one.yaml") << "nodes:\n  - {id: source, type: scalar_source, params: {count: 1}}\n"
                                     "  - {id: slow, type: work, inputs: {in: source/value}, params: {micros: 50000}}\n"
                                     "  - {id: console, type: console_sink}\n";
  auto r = cli("run " + (dir / "one.yaml").string());
  ASSERT_EQ(r.code, 0) << r.out;
  const auto at = r.out.find(" fps | frames 1 |");
  ASSERT_NE(at, std::string::npos) << r.out;
  const auto from = r.out.rfind(' ', at - 1) + 1;
  const double fps = std::stod(r.out.substr(from, at - from));
  EXPECT_GT(fps, 5.0);
  EXPECT_LT(fps, 25.0);
  // Dropped frames (policy latest, read flat out, one thread) are counted as
  // dropped only: the per-mode counts add up to the frames that were decided.
  std::ofstream(dir / "many.yaml") << "execution: {threads: 1}\nnodes:\n"
                                      "  - {id: source, type: scalar_source, params: {count: 200}}\n"
                                      "  - {id: slow, type: work, inputs: {in: source/value}, params: {micros: 500}}\n"
                                      "  - {id: console, type: console_sink}\n";
  r = cli("run " + (dir / "many.yaml").string() + " --policy latest");
  ASSERT_EQ(r.code, 0) << r.out;
  const auto line = r.out.find("frames 200 | none=");
  ASSERT_NE(line, std::string::npos) << r.out;
  const auto none = std::stoul(r.out.substr(line + 18));
  const auto d = r.out.find("dropped ", line);
  const auto dropped = std::stoul(r.out.substr(d + 8));
  EXPECT_GT(dropped, 0u);
  EXPECT_EQ(none + dropped, 200u);
}

TEST(Cli, VersionAndAMetadataSidecarRecordWhatProducedAResult) {
  const auto v = cli("--version");
  EXPECT_EQ(v.code, 0);
  EXPECT_THAT(v.out, HasSubstr("graspflow 0.1.0"));
  const auto dir = temp_dir("meta");
  const std::string out = (dir / "r.jsonl").string();
  const auto r = cli("run " + kDemo + " --output " + out + " --set source.count=40 --set smooth.factor=2");
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream in(out + ".meta.json");
  ASSERT_TRUE(in.good());
  const auto j = nlohmann::json::parse(in);
  EXPECT_THAT(j["graspflow"].get<std::string>(), HasSubstr("0.1.0"));
  EXPECT_THAT(j["graph"].get<std::string>(), HasSubstr("graphs/demo.yaml"));
  EXPECT_EQ(j["set"].size(), 2u);
  EXPECT_EQ(j["frames"].get<int>(), 40);
  std::map<std::string, nlohmann::json> nodes;
  for (const auto& n : j["nodes"]) nodes[n["id"].get<std::string>()] = n;
  EXPECT_EQ(nodes.at("source")["params"]["count"].get<std::string>(), "40");   // overridden
  EXPECT_EQ(nodes.at("smooth")["params"]["factor"].get<std::string>(), "2");   // overridden
  EXPECT_EQ(nodes.at("source")["params"]["seed"].get<std::string>(), "7");     // the graph's
  EXPECT_EQ(nodes.at("source")["params"]["start"].get<std::string>(), "0");    // the default
  // No sidecar beside a device.
  EXPECT_EQ(cli("run " + kDemo + " --output /dev/null --set source.count=5").code, 0);
  EXPECT_FALSE(fs::exists("/dev/null.meta.json"));
}

TEST(Cli, NodesDocumentsTypesAndDotDrawsModeClusters) {
  const auto all = cli("nodes");
  ASSERT_EQ(all.code, 0);
  for (const char* type : {"scalar_source", "scale", "mode_gate", "jsonl_sink", "scalar_band"})
    EXPECT_THAT(all.out, HasSubstr(type));
  const auto one = cli("nodes scale");
  EXPECT_THAT(one.out, HasSubstr("factor"));
  EXPECT_THAT(one.out, HasSubstr("default 1"));
  EXPECT_EQ(cli("nodes nosuch").code, 2);
  const auto dot = cli("dot " + kDemo);
  ASSERT_EQ(dot.code, 0);
  EXPECT_THAT(dot.out, HasSubstr("digraph"));
  EXPECT_THAT(dot.out, HasSubstr("subgraph \"cluster_high\""));
  EXPECT_THAT(dot.out, HasSubstr("\"gate\" -> \"high/double\""));
}

TEST(Cli, InterruptFlushesResults) {
  // An endless live source; SIGINT, SIGTERM or SIGHUP (a closed terminal)
  // after a moment must end the run cleanly, every line written.
  for (const char* sig : {"INT", "TERM", "HUP"}) {
    const auto dir = temp_dir(std::string("signal_") + sig);
    const std::string out = (dir / "r.jsonl").string();
    const std::string cmd = std::string("timeout --preserve-status -s ") + sig + " 1 " + GRASPFLOW_CLI + " run " +
                            kDemo + " --set source.count=0 --set source.realtime=true --output " + out +
                            " --profile " + (dir / "p.json").string() + " --log-level warn > /dev/null 2>&1";
    const int status = std::system(cmd.c_str());
    ASSERT_TRUE(WIFEXITED(status)) << sig;
    EXPECT_EQ(WEXITSTATUS(status), 0) << sig;
    std::ifstream in(out);
    std::string line;
    std::uint64_t n = 0;
    while (std::getline(in, line)) EXPECT_EQ(nlohmann::json::parse(line)["frame"], n++) << sig;
    EXPECT_GT(n, 10u) << sig;  // ~60 frames per second
    EXPECT_TRUE(fs::exists(dir / "p.json")) << sig;
  }
}

// Results piped into a reader that stops early (`| head`): no death by
// SIGPIPE; the run ends, says output was lost (exit 1), and still writes its
// profile. The log is on stderr, so stdout carries only the results.
TEST(Cli, AClosedPipeIsLostOutputNotACrash) {
  const auto dir = temp_dir("sigpipe");
  const std::string cmd = std::string("bash -c '") + GRASPFLOW_CLI + " run " + kDemo +
                          " --frames 20000 --output /dev/stdout --profile " + (dir / "p.json").string() +
                          " 2> " + (dir / "log.txt").string() + " | head -c 100 > " + (dir / "head.txt").string() +
                          "; exit ${PIPESTATUS[0]}'";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 1);  // 141 would be death by SIGPIPE
  EXPECT_TRUE(fs::exists(dir / "p.json"));
  std::ifstream head(dir / "head.txt");
  std::string first;
  std::getline(head, first);
  EXPECT_THAT(first, testing::StartsWith("{\"frame\":0,"));  // results, not log lines
  std::ifstream log(dir / "log.txt");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_THAT(text, HasSubstr("output lost"));
}

}  // namespace
