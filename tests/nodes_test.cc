// Node-level tests: the plain functions, each node through the harness
// (inline YAML config, injected messages, collected outputs), and the YAML
// usage snippets in the node specs, loaded so that they stay true.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <set>
#include <sstream>
#include <thread>
#include <nlohmann/json.hpp>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include "builtin/external_source.h"
#include "support/temp_path.h"
#include "builtin/scalar_band_mode.h"
#include "builtin/scalar_nodes.h"
#include "graspflow/graph.h"
#include "graspflow/registry.h"
#include "graspflow/testing.h"
#include "messages/messages.h"
#include "builtin/result_sinks.h"

namespace graspflow::test {
namespace {

using ::testing::HasSubstr;
using testing::NodeHarness;

TEST(SignalAt, RampPlusSine) {
  const demo::SignalSpec spec{1.0, 0.5, 2.0, 4.0};
  EXPECT_DOUBLE_EQ(demo::signal_at(spec, 0), 1.0);
  EXPECT_NEAR(demo::signal_at(spec, 1), 1.0 + 0.5 + 2.0, 1e-12);  // sin(pi/2) = 1
  EXPECT_NEAR(demo::signal_at(spec, 3), 1.0 + 1.5 - 2.0, 1e-12);
}

TEST(FrameJitter, DeterministicAndInRange) {
  for (std::uint64_t f = 0; f < 1000; ++f) {
    const double j = demo::frame_jitter_us(42, f, 100.0);
    EXPECT_GE(j, 0.0);
    EXPECT_LT(j, 100.0);
    EXPECT_EQ(j, demo::frame_jitter_us(42, f, 100.0));
  }
  EXPECT_NE(demo::frame_jitter_us(1, 5, 100.0), demo::frame_jitter_us(2, 5, 100.0));
  EXPECT_EQ(demo::frame_jitter_us(1, 5, 0.0), 0.0);
}

TEST(BandConfidence, EdgesSoftnessAndNaN) {
  EXPECT_FALSE(demo::band_confidence(1.0, 0.0, 1.0, 0.0));  // max is exclusive
  EXPECT_EQ(*demo::band_confidence(0.0, 0.0, 1.0, 0.0), 1.0);
  EXPECT_NEAR(*demo::band_confidence(0.3, 0.0, 1.0, 0.3), 1.0 - std::exp(-1.0), 1e-12);
  EXPECT_FALSE(demo::band_confidence(std::nan(""), -1e9, 1e9, 0.0));
}

TEST(ScaleNode, ScalesAndOffsets) {
  NodeHarness dut("scale", "{factor: 3, offset: 1}");
  dut.set("in", Scalar{2.0});
  dut.run();
  ASSERT_NE(dut.output<Scalar>("out"), nullptr);
  EXPECT_DOUBLE_EQ(dut.output<Scalar>("out")->value, 7.0);
}

TEST(ScaleNode, MissingRequiredInputThrowsNodeError) {
  NodeHarness dut("scale");
  EXPECT_THROW(dut.run(), NodeError);
}

TEST(NodeHarness, RejectsBadParamsAndPorts) {
  EXPECT_THROW(NodeHarness("scale", "{factor: nope}"), GraphError);
  EXPECT_THROW(NodeHarness("no_such_type"), GraphError);
  NodeHarness dut("scale");
  EXPECT_THROW(dut.set("inn", Scalar{1}), std::invalid_argument);
  EXPECT_THROW(dut.set("in", GateDecision{}), std::invalid_argument);
}

TEST(AddNode, OptionalSecondTerm) {
  NodeHarness dut("add");
  dut.set("a", Scalar{2.0});
  dut.run();
  EXPECT_DOUBLE_EQ(dut.output<Scalar>("sum")->value, 2.0);
  dut.set("b", Scalar{5.0});
  dut.run();
  EXPECT_DOUBLE_EQ(dut.output<Scalar>("sum")->value, 7.0);
}

TEST(FaultNode, ThrowsOnChosenFramesOnly) {
  NodeHarness dut("fault", "{frames: [3], every: 5, message: boom}");
  dut.set("in", Scalar{1.0});
  for (std::uint64_t f = 0; f < 12; ++f) {
    dut.set_frame(f);
    if (f == 3 || f % 5 == 0) {
      try {
        dut.run();
        ADD_FAILURE() << "frame " << f << " should fail";
      } catch (const NodeError& e) {
        EXPECT_THAT(e.what(), HasSubstr("boom at frame " + std::to_string(f)));
      }
    } else {
      EXPECT_NO_THROW(dut.run()) << f;
      EXPECT_DOUBLE_EQ(dut.output<Scalar>("out")->value, 1.0);
    }
  }
}

TEST(RunningSumNode, KeepsState) {
  NodeHarness dut("running_sum");
  for (double v : {1.0, 2.0, 3.5}) {
    dut.set("in", Scalar{v});
    dut.run();
  }
  EXPECT_DOUBLE_EQ(dut.output<Scalar>("sum")->value, 6.5);
}

// The gravity filter forgets across a gap in time: independent shots a second
// apart (camera moved between them) must not be averaged into a tilted
// gravity, while frames 1/30 s apart are smoothed.
TEST(GravityNode, RestartsItsFilterAfterAGapInTime) {
  NodeHarness dut("gravity", "{smoothing: 0.5, snap_deg: 0}");  // snap: the next test
  auto imu = [](Vec3 accel) {
    ImuSample s;
    s.accel = accel;  // camera frame = IMU frame; at rest: points up
    return s;
  };
  auto down = [&]() { return dut.output<Gravity>("gravity")->down; };
  dut.set_frame(0, 100.0).set("imu", imu({0, -9.81, 0}));
  ASSERT_TRUE(dut.run());
  EXPECT_NEAR(down()[1], 1.0, 1e-12);
  // 1/30 s later the camera reads gravity along z: half-way after one sample.
  dut.clear();
  dut.set_frame(1, 100.0 + 1.0 / 30).set("imu", imu({0, 0, -9.81}));
  ASSERT_TRUE(dut.run());
  EXPECT_NEAR(down()[1], std::sqrt(0.5), 1e-9);
  EXPECT_NEAR(down()[2], std::sqrt(0.5), 1e-9);
  // One second later (an independent shot): only the new sample counts.
  dut.clear();
  dut.set_frame(2, 101.1).set("imu", imu({-9.81, 0, 0}));
  ASSERT_TRUE(dut.run());
  EXPECT_NEAR(down()[0], 1.0, 1e-12);
  // restart_gap: 0 keeps filtering across any gap.
  NodeHarness keep("gravity", "{smoothing: 0.5, restart_gap: 0, snap_deg: 0}");
  keep.set_frame(0, 100.0).set("imu", imu({0, -9.81, 0}));
  ASSERT_TRUE(keep.run());
  keep.clear();
  keep.set_frame(1, 200.0).set("imu", imu({0, 0, -9.81}));
  ASSERT_TRUE(keep.run());
  EXPECT_NEAR(keep.output<Gravity>("gravity")->down[2], std::sqrt(0.5), 1e-9);
}

// A new pose with no gap in time (recordings spliced together, a turn faster
// than the filter follows): a sample beyond snap_deg from the filtered
// gravity restarts the filter from it, while a sample within it is smoothed.
TEST(GravityNode, SnapsToANewPoseBeyondSnapDeg) {
  auto imu = [](Vec3 accel) {
    ImuSample s;
    s.accel = accel;
    return s;
  };
  auto feed = [&](NodeHarness& dut, std::uint64_t frame, Vec3 accel) {
    dut.clear();
    dut.set_frame(frame, static_cast<double>(frame) / 30.0).set("imu", imu(accel));
    EXPECT_TRUE(dut.run());
    return dut.output<Gravity>("gravity")->down;
  };
  const double t20 = std::tan(20 * std::numbers::pi / 180);
  NodeHarness dut("gravity", "{smoothing: 0.5, snap_deg: 30}");
  feed(dut, 0, {0, -9.81, 0});
  // 20 deg off (a reach's acceleration): filtered, about half-way.
  Vec3 d = feed(dut, 1, {0, -9.81, -9.81 * t20});
  EXPECT_NEAR(std::atan2(d[2], d[1]) * 180 / std::numbers::pi, 10.0, 0.5);
  // 90 deg off: the new pose at once.
  d = feed(dut, 2, {-9.81, 0, 0});
  EXPECT_NEAR(d[0], 1.0, 1e-12);
  // Two frames in a row with snap_frames 2: the first is smoothed.
  NodeHarness two("gravity", "{smoothing: 0.5, snap_deg: 30, snap_frames: 2}");
  feed(two, 0, {0, -9.81, 0});
  d = feed(two, 1, {0, 0, -9.81});
  EXPECT_NEAR(d[1], std::sqrt(0.5), 1e-9);
  d = feed(two, 2, {0, 0, -9.81});
  EXPECT_NEAR(d[2], 1.0, 1e-12);
  // snap_deg 0: never.
  NodeHarness never("gravity", "{smoothing: 0.5, snap_deg: 0}");
  feed(never, 0, {0, -9.81, 0});
  d = feed(never, 1, {0, 0, -9.81});
  EXPECT_NEAR(d[2], std::sqrt(0.5), 1e-9);
}

// An accelerometer of zeros is no gravity, and the run says so once.
TEST(GravityNode, AZeroAccelerometerIsNoGravityWithAWarning) {
  auto ring = std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(16);
  auto previous = spdlog::default_logger();
  spdlog::set_default_logger(std::make_shared<spdlog::logger>("capture", ring));
  NodeHarness dut("gravity");
  for (int i = 0; i < 3; ++i) {
    dut.clear();
    dut.set_frame(static_cast<std::uint64_t>(i), 0.1 * i).set("imu", ImuSample{});
    ASSERT_TRUE(dut.run());
    EXPECT_FALSE(dut.output<Gravity>("gravity")->known);
  }
  spdlog::set_default_logger(previous);
  const auto lines = ring->last_formatted();
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_THAT(lines[0], HasSubstr("accelerometer reads 0.00 m/s^2"));
}

TEST(ScalarSourceNode, ListedValuesThenEndOfStream) {
  NodeHarness dut("scalar_source", "{values: [4, 5], frame_hz: 10}");
  EXPECT_TRUE(dut.run());
  EXPECT_DOUBLE_EQ(dut.output<Scalar>("value")->value, 4.0);
  EXPECT_TRUE(dut.run());
  EXPECT_DOUBLE_EQ(dut.output<Scalar>("value")->value, 5.0);
  EXPECT_FALSE(dut.run());
}

TEST(ScalarSourceNode, SeededNoiseIsReproducibleAndHasTheRequestedStd) {
  auto sample = [](int seed) {
    NodeHarness dut("scalar_source",
                    "{count: 4000, amplitude: 0, noise_std: 0.5, seed: " + std::to_string(seed) + "}");
    std::vector<double> v;
    while (dut.run()) v.push_back(dut.output<Scalar>("value")->value);
    return v;
  };
  const auto a = sample(3), b = sample(3), c = sample(4);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  double sum = 0, sq = 0;
  for (double x : a) sum += x, sq += x * x;
  const double n = static_cast<double>(a.size());
  const double mean = sum / n;
  const double std = std::sqrt(sq / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 0.03);        // 4 sigma of the mean estimate
  EXPECT_NEAR(std, 0.5, 0.5 * 0.05);   // within 5 %
}

TEST(ResultLine, HasTheDesignFieldsInOrder) {
  FrameRecord r;
  r.frame = 12;
  r.stamp = 1.25;
  r.mode = "tabletop";
  r.outcome = Outcome::kProcessed;
  r.confidence = 0.93;
  r.latency_ms = 1.8;
  r.raw_mode = "doorknob";  // the frame alone said doorknob; the switching policy kept tabletop
  r.raw_confidence = 0.5;
  const std::string line = sinks::format_result_line(r, nullptr);
  EXPECT_EQ(line,
            R"({"frame":12,"stamp":1.25,"mode":"tabletop","outcome":"processed","confidence":0.93,)"
            R"("plane":null,"objects":[],"target":null,"latency_ms":1.8,)"
            R"("raw_mode":"doorknob","raw_confidence":0.5})");
  r.outcome = Outcome::kFailed;
  r.failed_node = "ransac";
  r.error = "boom";
  const Scalar nan_value{std::nan("")};
  const auto j = nlohmann::json::parse(sinks::format_result_line(r, &nan_value));
  EXPECT_EQ(j["outcome"], "failed");
  EXPECT_EQ(j["failed_node"], "ransac");
  EXPECT_TRUE(j["value"].is_null());  // NaN is not valid JSON: written as null
  // A found plane: the format's fields, then its shape and the inlier band used.
  PlaneEstimate plane;
  plane.found = true;
  plane.normal = {0, -1, 0};
  plane.d = 0.41;
  plane.inliers = 12000;
  plane.outliers = 3000;
  plane.orientation = Orientation::kHorizontal;
  plane.span = {0.8, 0.5};
  plane.curvature = 0.3;
  plane.band = 0.004;
  const auto p = nlohmann::json::parse(sinks::format_result_line(r, nullptr, &plane))["plane"];
  EXPECT_EQ(p["orientation"], "horizontal");
  EXPECT_EQ(p["inliers"].get<int>(), 12000);
  EXPECT_DOUBLE_EQ(p["d"].get<double>(), 0.41);
  EXPECT_DOUBLE_EQ(p["span"][1].get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(p["band"].get<double>(), 0.004);
  // A target from the hand's approach carries its confidence; the detector's does not.
  Objects objs;
  objs.objects.resize(2);
  objs.target = 1;
  auto line_of = [&] { return nlohmann::json::parse(sinks::format_result_line(r, nullptr, nullptr, &objs)); };
  EXPECT_EQ(line_of()["target"].get<int>(), 1);
  EXPECT_FALSE(line_of().contains("target_confidence"));
  objs.target_confidence = 0.8125;
  EXPECT_DOUBLE_EQ(line_of()["target_confidence"].get<double>(), 0.813);  // to 3 decimals
}

TEST(JsonlSink, WritesOneLinePerFrameAndReportsUnwritablePaths) {
  const auto dir = temp_path("graspflow_jsonl_test");
  std::filesystem::remove_all(dir);
  const auto path = (dir / "sub" / "r.jsonl").string();
  {
    NodeHarness dut("jsonl_sink", "{path: '" + path + "'}");
    for (std::uint64_t f = 0; f < 3; ++f) {
      FrameRecord r;
      r.frame = f;
      dut.consume(r);
    }
    dut.close();
  }
  std::ifstream in(path);
  std::string line;
  int lines = 0;
  while (std::getline(in, line)) EXPECT_EQ(nlohmann::json::parse(line)["frame"], lines++);
  EXPECT_EQ(lines, 3);
  // Not creatable (as root too): an error when the run starts, before a frame.
  NodeHarness proc("jsonl_sink", "{path: /proc/no/such/dir/r.jsonl}");
  EXPECT_THROW(proc.consume(FrameRecord{}), std::runtime_error);
}

// No run that never ran, failed to load, or did not finish destroys an
// existing results file; a finished run replaces it in one step.
TEST(JsonlSink, AnExistingResultsFileSurvivesEveryRunThatDidNotFinish) {
  const auto dir = temp_path("graspflow_jsonl_keep");
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "r.jsonl").string();
  const std::string good = "{\"frame\":0}\n";
  auto content = [&] {
    std::ifstream in(path);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  auto reset = [&] { std::ofstream(path) << good; };
  const std::string graph = "nodes:\n  - {id: source, type: scalar_source, params: {count: 5}}\n"
                            "  - {id: results, type: jsonl_sink, inputs: {value: source/value}, "
                            "params: {path: '" + path + "'}}\n";
  reset();
  { Graph g = Graph::from_string(graph); }  // validated, built, never run
  EXPECT_EQ(content(), good);
  LoadOptions typo;
  typo.overrides = {Override::parse("source.cuont=3")};
  EXPECT_THROW(Graph::from_string(graph, typo), GraphError);  // fails to load
  EXPECT_EQ(content(), good);
  {
    NodeHarness dut("jsonl_sink", "{path: '" + path + "'}");
    FrameRecord r;
    dut.consume(r);  // a run that stops before its end: never closed
  }
  EXPECT_EQ(content(), good);
  Graph g = Graph::from_string(graph);
  EXPECT_EQ(g.run().frames, 5u);  // finished: the new stream replaces the file
  std::istringstream lines(content());
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) EXPECT_EQ(nlohmann::json::parse(line)["frame"], n++);
  EXPECT_EQ(n, 5);
  for (const auto& e : std::filesystem::directory_iterator(dir))  // no temporary left behind
    EXPECT_EQ(e.path().filename(), "r.jsonl");
}

// Building a graph (validate, dot, a fuzzer) creates nothing: the output
// folders appear when the run starts. A place that could never be created
// is still an error when the graph is built.
TEST(Sinks, BuildingAGraphCreatesNoFolderTheRunCreatesThem) {
  const auto dir = temp_path("graspflow_sink_folders");
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string jsonl = (dir / "a" / "b" / "r.jsonl").string();
  const std::string overlay = (dir / "c" / "overlay").string();
  const std::string graph =
      "nodes:\n  - {id: source, type: scalar_source, params: {count: 2}}\n"
      "  - {id: results, type: jsonl_sink, inputs: {value: source/value}, params: {path: '" + jsonl + "'}}\n"
      "  - {id: overlay, type: overlay_png, params: {dir: '" + overlay + "'}}\n";
  {
    Graph g = Graph::from_string(graph);
    EXPECT_FALSE(std::filesystem::exists(dir / "a"));
    EXPECT_FALSE(std::filesystem::exists(dir / "c"));
    EXPECT_EQ(g.run().frames, 2u);
  }
  EXPECT_TRUE(std::filesystem::is_regular_file(jsonl));
  EXPECT_TRUE(std::filesystem::is_directory(overlay));
  std::ofstream(dir / "file") << "x";
  EXPECT_THROW(NodeHarness("overlay_png", "{dir: '" + (dir / "file" / "sub").string() + "'}"), std::runtime_error);
  EXPECT_THROW(NodeHarness("jsonl_sink", "{path: '" + (dir / "file" / "r.jsonl").string() + "'}"), std::runtime_error);
}

// Which sources pace themselves (so `policy: latest` needs no --realtime):
// live sources and subscriptions always, a recording when replayed at its
// stamps (`realtime: true`), a PCD file never.
// openni2_test covers an .oni recording.
TEST(NodeSpecs, LiveSourcesAndPacedReplaysPaceThemselves) {
  auto paced = [](const std::string& type, const std::string& params) {
    return Graph::from_string("nodes:\n  - {id: source, type: " + type + ", params: " + params + "}\n")
        .source_paces_itself();
  };
  const std::string data = GRASPFLOW_SOURCE_DIR "/tests/data";
  const std::string scene = "scene: " GRASPFLOW_SOURCE_DIR "/configs/scenes/table_objects.yaml, frames: 1";
  const std::string tum = "path: " + data + "/tum_table3";
  for (const auto& [type, params] : std::vector<std::pair<std::string, std::string>>{
           {"sim_source", scene}, {"tum_source", tum}, {"scalar_source", "count: 1"}}) {
    EXPECT_FALSE(paced(type, "{" + params + "}")) << type;
    EXPECT_TRUE(paced(type, "{" + params + ", realtime: true}")) << type;
  }
  EXPECT_FALSE(paced("pcd_source", "{path: " + data + "/real/milk_cartoon_all_small_clorox.pcd}"));
  EXPECT_TRUE(paced("external_source", "{channel: paces_itself_test}"));
}

TEST(NodeSpecs, EveryRegisteredTypeIsDocumented) {
  const std::string doc = describe_node_types();
  for (const auto& name : Registry::instance().node_names()) {
    EXPECT_THAT(doc, HasSubstr(name + "  [")) << name;
    EXPECT_FALSE(Registry::instance().node(name)->spec.doc().empty()) << name;
  }
  for (const auto& name : Registry::instance().mode_names()) EXPECT_THAT(doc, HasSubstr(name));
  EXPECT_THAT(describe_node_types("scale"), HasSubstr("factor"));
  EXPECT_THROW(describe_node_types("nope"), std::invalid_argument);
  // `--input PATH` picks a reader; `graspflow nodes` says which sources are readers.
  EXPECT_THAT(describe_node_types("tum_source"), HasSubstr("[source, serial, reader]"));
  EXPECT_THAT(describe_node_types("pcd_source"), HasSubstr("[source, serial, reader]"));
  EXPECT_THAT(describe_node_types("sim_source"), HasSubstr("[source, serial]"));
}

// Producers a snippet may read from without declaring them: the perception
// pipeline's usual ids. Each entry lists what it needs itself.
struct SnippetProducer {
  const char* id;
  const char* entry;
  std::vector<const char*> needs;
};
const std::vector<SnippetProducer>& snippet_producers() {
  static const std::vector<SnippetProducer> producers = {
      {"cloud", "{id: cloud, type: range_to_cloud, inputs: {depth: source/depth}}", {}},
      {"gravity", "{id: gravity, type: gravity, inputs: {imu: source/imu}}", {}},
      {"plane", "{id: plane, type: ransac_plane, inputs: {cloud: cloud/cloud, gravity: gravity/gravity}}",
       {"cloud", "gravity"}},
      {"segment", "{id: segment, type: plane_objects, inputs: {cloud: cloud/cloud, plane: plane/plane}}",
       {"cloud", "plane"}},
      {"gate",
       "{id: gate, type: mode_gate, inputs: {plane: plane/plane, cloud: cloud/cloud, gravity: "
       "gravity/gravity}, modes: {tabletop: {subgraph: " GRASPFLOW_SOURCE_DIR
       "/graphs/modes/tabletop.yaml}, pot_handle: {subgraph: " GRASPFLOW_SOURCE_DIR
       "/graphs/modes/pot_handle.yaml}}}",
       {"plane", "cloud", "gravity"}},
  };
  return producers;
}

// Every node type documents itself with a YAML example, and every example
// loads and runs (with the producers it reads added around it).
// external_source: frames pushed from another thread while the graph runs,
// through a channel smaller than the run, reach the graph in push order with
// their stamps; the stream ends when the channel is closed.
TEST(ExternalSource, FramesPushedWhileRunningArriveInOrderThenTheStreamEnds) {
  auto channel = sources::FrameChannel::open("ext_test");
  channel->capacity = 2;
  Graph g = Graph::from_string(
      "execution: {threads: 2, max_in_flight: 3}\n"
      "nodes:\n"
      "  - {id: source, type: external_source, params: {channel: ext_test}}\n"
      "  - {id: stats, type: depth_stats, inputs: {depth: source/depth}}\n");
  sources::FrameChannel::release("ext_test");
  constexpr int kFrames = 40;
  std::thread producer([&] {
    for (int i = 0; i < kFrames; ++i) {
      DepthFrame f;
      f.camera = {8, 6, 8.0, 8.0, 3.5, 2.5, 0.05, 5.0, {}};
      f.depth.assign(48, 0.1f + 0.01f * static_cast<float>(i));
      ImuSample imu;
      imu.accel = {0, -9.81, 0};
      channel->push(std::move(f), imu, 0.5 * i);
    }
    channel->close();
  });
  std::vector<double> stamps;
  RunOptions run;
  run.on_frame = [&](const FrameRecord& r) {
    EXPECT_EQ(r.outcome, Outcome::kProcessed) << r.frame << ": " << r.error;
    stamps.push_back(r.stamp);
  };
  const RunReport report = g.run(run);
  producer.join();
  EXPECT_EQ(report.frames, static_cast<std::uint64_t>(kFrames));
  ASSERT_EQ(stamps.size(), static_cast<std::size_t>(kFrames));
  for (int i = 0; i < kFrames; ++i) EXPECT_DOUBLE_EQ(stamps[static_cast<std::size_t>(i)], 0.5 * i);
  EXPECT_THROW(channel->push({}, std::nullopt, 0.0), std::logic_error);  // closed
}

TEST(NodeSpecs, EveryNodeTypeHasAUsageSnippetThatLoads) {
  const auto dir = temp_path("graspflow_snippets");
  std::filesystem::create_directories(dir);
  int checked = 0;
  for (const auto& name : Registry::instance().node_names()) {
    const NodeType* t = Registry::instance().node(name);
    if (t->origin != "builtin") continue;  // plug-ins are checked by their own tests
    if (!t->contract_errors.empty()) continue;  // a deliberately broken test type (executor_test)
    std::string snippet = t->spec.example_yaml();
    if (snippet.empty()) {
      ADD_FAILURE() << "node type '" << name << "' has no YAML example (NodeSpec::example)";
      continue;
    }
    // Indent the snippet under `nodes:` and add what it reads from.
    std::string indented;
    for (std::size_t start = 0; start < snippet.size();) {
      const auto end = snippet.find('\n', start);
      indented += "  " + snippet.substr(start, end - start) + "\n";
      if (end == std::string::npos) break;
      start = end + 1;
    }
    std::string yaml = "nodes:\n" + indented;
    std::set<std::string> added;
    std::function<void(const std::string&)> add = [&](const std::string& id) {
      if (added.count(id) || snippet.find("id: " + id + "\n") != std::string::npos) return;
      for (const auto& p : snippet_producers()) {
        if (id != p.id) continue;
        added.insert(id);
        for (const char* need : p.needs) add(need);
        yaml += std::string("  - ") + p.entry + "\n";
      }
    };
    for (const auto& p : snippet_producers())
      if (snippet.find(std::string(p.id) + "/") != std::string::npos) add(p.id);
    const bool perception = snippet.find("source/depth") != std::string::npos ||
                            snippet.find("source/imu") != std::string::npos || !added.empty();
    if (t->spec.kind() != NodeKind::kSource)
      yaml += perception ? "  - {id: source, type: sim_source, params: {scene: "
                           "configs/scenes/table_objects.yaml, frames: 3}}\n"
                         : "  - {id: source, type: scalar_source, params: {count: 3}}\n";
    LoadOptions load;
    if (name == "jsonl_sink") load.overrides = {Override::parse("results.path=" + (dir / "s.jsonl").string())};
    if (name == "overlay_png") load.overrides = {Override::parse("overlay.dir=" + (dir / "overlay").string())};
    try {
      Graph g = Graph::from_string(yaml, load, dir.string());
      // A live camera's snippet loads; it runs without hardware only through
      // a replay library (live_test.cc: freenect_source under fakenect;
      // openni2_test.cc: openni2_source over a replay driver), and a ROS 2
      // camera only with a publisher (dds_test.cc: dds_source).
      // The program's frames: pushed before the run, then the channel closed.
      if (name == "external_source") {
        auto channel = sources::FrameChannel::open("cam");
        DepthFrame f;
        f.camera = {8, 6, 8.0, 8.0, 3.5, 2.5, 0.05, 5.0, {}};
        f.depth.assign(48, 0.5f);
        channel->push(f, std::nullopt, 0.0);
        channel->push(f, std::nullopt, 0.1);
        channel->close();
        sources::FrameChannel::release("cam");
      }
      if (name != "freenect_source" && name != "openni2_source" && name != "dds_source") {
        EXPECT_GT(g.run().frames, 0u) << name;
      }
      ++checked;
    } catch (const GraphError& e) {
      ADD_FAILURE() << name << " snippet does not load:\n" << yaml << e.what();
    }
  }
  EXPECT_GE(checked, 19);
}

}  // namespace
}  // namespace graspflow::test
