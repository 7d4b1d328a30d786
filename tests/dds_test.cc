// ROS 2 over DDS: the conversions on their own, a graph split over two
// processes (dds_sink -> dds_source) against the same graph in one, and what a
// ROS 2 subscriber receives from dds_sink. Every test talks over loopback
// only (a Cyclone DDS configuration of the test's own, no multicast) on a
// domain of its own, so parallel test runs do not hear each other.
#include <dds/dds.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "dds/dds_bridge.h"
#include "graspflow/config.h"
#include "ros2_msgs.h"
#include "support/command.h"
#include "support/graph_harness.h"
#include "support/temp_path.h"

namespace graspflow::test {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// Loopback only, unicast discovery (configs/dds/loopback.xml): works without
// a network or multicast. Set before the first participant is made.
const fs::path& loopback_config() {
  static const fs::path path = [] {
    const fs::path p = GRASPFLOW_SOURCE_DIR "/configs/dds/loopback.xml";
    ::setenv("CYCLONEDDS_URI", ("file://" + p.string()).c_str(), 1);
    return p;
  }();
  return path;
}

// A domain per test process and use: 1-230.
int fresh_domain() {
  static int next = 0;
  return 1 + static_cast<int>((::getpid() * 7 + next++) % 230);
}

TEST(DdsBridge, DepthAs32FC1IsLosslessAndInvalidPixelsStayInvalid) {
  DepthFrame f;
  f.camera = {4, 3, 100.0, 100.0, 1.5, 1.0, 0.1, 2.0, {}};
  f.depth = {0.5f, 0.0f, 0.7f, 0.8f, 1.25f, 0.33333334f, 0.9f, 0.91f, 0.92f, 0.93f, 0.94f, 0.95f};
  f.flags.assign(f.depth.size(), kPixelValid);
  f.flags[3] = kPixelFlying;  // depth but flagged: invalid
  const dds::ImageData img = dds::encode_depth(f);
  EXPECT_EQ(img.encoding, "32FC1");
  EXPECT_EQ(img.step, 16u);
  ASSERT_EQ(img.data.size(), 48u);
  const DepthFrame back = dds::decode_depth(img, f.camera);
  ASSERT_EQ(back.depth.size(), f.depth.size());
  for (std::size_t i = 0; i < f.depth.size(); ++i) {
    const bool valid = f.depth[i] > 0 && f.flags[i] == kPixelValid;
    EXPECT_EQ(back.flags[i] == kPixelValid, valid) << i;
    if (valid) {
      EXPECT_EQ(back.depth[i], f.depth[i]) << i;  // bit for bit
    }
  }
}

TEST(DdsBridge, SixteenBitDepthIsMillimetresInEitherByteOrder) {
  dds::ImageData img;
  img.width = 2, img.height = 1, img.step = 6;  // a row padded by 2 bytes
  img.encoding = "16UC1";
  img.bigendian = true;
  img.data = {0x01, 0xF4, 0x00, 0x00, 0xEE, 0xEE};  // 500 mm, 0 (no depth), padding
  CameraIntrinsics cam;
  const DepthFrame f = dds::decode_depth(img, cam);
  ASSERT_EQ(f.depth.size(), 2u);
  EXPECT_FLOAT_EQ(f.depth[0], 0.5f);
  EXPECT_EQ(f.flags[1], kPixelNoReturn);
  EXPECT_EQ(f.camera.width, 2);
  img.bigendian = false;
  img.data = {0xF4, 0x01, 0x00, 0x00, 0, 0};
  EXPECT_FLOAT_EQ(dds::decode_depth(img, cam).depth[0], 0.5f);
  // What is wrong is said.
  auto error = [&](dds::ImageData bad) {
    try {
      dds::decode_depth(bad, cam);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  dds::ImageData rgb = img;
  rgb.encoding = "rgb8";
  EXPECT_THAT(error(rgb), HasSubstr("encoding 'rgb8'"));
  dds::ImageData narrow = img;
  narrow.step = 3;
  EXPECT_THAT(error(narrow), HasSubstr("step 3 is less than width 2 x 2 bytes"));
  dds::ImageData short_data = img;
  short_data.data.resize(4);
  EXPECT_THAT(error(short_data), HasSubstr("holds 4 bytes"));
}

TEST(DdsBridge, StampsTopicsQosAndCameraMatrix) {
  for (double t : {0.0, 0.033333333, 1305031102.160407, 12.999999999})
    EXPECT_NEAR(dds::from_stamp(dds::to_stamp(t)), t, 1e-6 * std::max(1.0, std::abs(t)) * 1e-3 + 1e-9) << t;
  EXPECT_EQ(dds::to_stamp(12.9999999999).sec, 13);
  EXPECT_EQ(dds::dds_topic("/camera/depth/image_raw"), "rt/camera/depth/image_raw");
  EXPECT_EQ(dds::dds_topic("graspflow/result"), "rt/graspflow/result");
  EXPECT_THROW(dds::parse_qos("fast"), ConfigError);
  CameraIntrinsics c;
  const CameraIntrinsics want{160, 120, 80.0, 88.95, 79.5, 59.5, 0.05, 1.0, {}};
  dds::apply_camera_k(dds::camera_k(want), 160, 120, c);
  EXPECT_EQ(c.width, 160);
  EXPECT_DOUBLE_EQ(c.fy, 88.95);
  EXPECT_DOUBLE_EQ(c.cx, 79.5);
  EXPECT_THROW(dds::apply_camera_k({0, 0, 1, 0, 0, 1, 0, 0, 1}, 1, 1, c), std::runtime_error);
}

TEST(DdsNodes, BadParametersAreErrorsAtLoad) {
  loopback_config();
  auto errors = [](const std::string& yaml) {
    try {
      Graph::from_string(yaml, {}, GRASPFLOW_TEST_DATA_DIR);
    } catch (const GraphError& e) {
      std::string all;
      for (const auto& d : e.diagnostics()) all += d.format() + "\n";
      return all;
    }
    return std::string("loaded");
  };
  EXPECT_THAT(errors("nodes:\n  - {id: s, type: dds_source, params: {path: camera}}\n"),
              HasSubstr("path 'camera' must begin with dds:"));
  EXPECT_THAT(errors("nodes:\n  - {id: s, type: dds_source, params: {qos: fast}}\n"), HasSubstr("qos"));
  EXPECT_THAT(errors("nodes:\n  - {id: s, type: scalar_source, params: {count: 1}}\n"
                     "  - {id: o, type: dds_sink, params: {publish: [result, video]}}\n"),
              HasSubstr("publish 'video': valid are camera, imu, cloud, result"));
}

// Where two JSON records differ: "" when they have the same keys, strings
// and integers and every other number agrees within `tol`; else the path of
// the first difference.
std::string json_difference(const nlohmann::json& a, const nlohmann::json& b, double tol, const std::string& at = "") {
  if (a.is_number_float() || b.is_number_float()) {
    if (!a.is_number() || !b.is_number()) return at;
    return std::abs(a.get<double>() - b.get<double>()) <= tol ? "" : at;
  }
  if (a.type() != b.type()) return at;
  if (a.is_object()) {
    if (a.size() != b.size()) return at;
    for (auto it = a.begin(); it != a.end(); ++it) {
      if (!b.contains(it.key())) return at + "/" + it.key();
      if (auto d = json_difference(it.value(), b[it.key()], tol, at + "/" + it.key()); !d.empty()) return d;
    }
    return "";
  }
  if (a.is_array()) {
    if (a.size() != b.size()) return at;
    for (std::size_t i = 0; i < a.size(); ++i)
      if (auto d = json_difference(a[i], b[i], tol, at + "/" + std::to_string(i)); !d.empty()) return d;
    return "";
  }
  return a == b ? "" : at;
}

// The paper graph split in two processes (the wrist: sim_source -> dds_sink;
// the analysis: dds_source -> the rest, `--input dds:/camera`) gives every
// frame, in order, with the results of the single-process run: same JSONL
// but for latency, stamps to the nanosecond (the crowded table's tracks once
// differed: a track's age of exactly its limit flipped with the stamp's last
// digit), and the tracker's filtered coordinates within a nanometre (their
// filter steps by the time between frames, which the nanosecond stamps carry
// with another last digit: they differ by ~1e-11 m).
TEST(DdsSplit, TwoProcessesGiveTheSameResultsAsOne) {
  const std::string uri = "file://" + loopback_config().string();
  const std::string cli = GRASPFLOW_CLI;
  const std::string src = GRASPFLOW_SOURCE_DIR;
  const fs::path dir = temp_path("dds_split");
  fs::create_directories(dir);
  for (const std::string scene : {"table_objects", "crowded_table", "door_lever", "pot_handle"}) {
    const int domain = fresh_domain();
    const std::string common = " --log-level warn run --threads 2 ";
    const std::string frames = " --set source.frames=60";
    const auto one = run_command(cli + common + src + "/graphs/paper.yaml --set source.scene=" + src +
                                 "/configs/scenes/" + scene + ".yaml" + frames + " --set overlay.enabled=false --output " +
                                 (dir / (scene + "_one.jsonl")).string());
    ASSERT_EQ(one.exit_code, 0) << one.output;
    // The camera the four scenes are seen through: its file gives the analysis
    // side the range and noise model (CameraInfo carries the intrinsics only).
    const std::string camera = src + "/configs/cameras/camboard_nano.yaml";
    const std::string wrist = "CYCLONEDDS_URI=" + uri + " " + cli + common + src +
                              "/graphs/wrist_dds.yaml --set source.scene=" + src + "/configs/scenes/" + scene +
                              ".yaml" + frames + " --set out.domain=" + std::to_string(domain) + " > " +
                              (dir / (scene + "_wrist.log")).string() + " 2>&1; echo $? > " +
                              (dir / (scene + "_wrist.rc")).string();
    const auto two = run_command("( " + wrist + " ) & CYCLONEDDS_URI=" + uri + " " + cli + common + src +
                                 "/graphs/paper.yaml --input dds:/camera --set source.domain=" +
                                 std::to_string(domain) + " --set source.camera=" + camera +
                                 " --set source.timeout_s=60 --set overlay.enabled=false --output " +
                                 (dir / (scene + "_two.jsonl")).string() + "; rc=$?; wait; exit $rc");
    ASSERT_EQ(two.exit_code, 0) << two.output;
    std::ifstream wrist_rc(dir / (scene + "_wrist.rc"));
    int rc = -1;
    wrist_rc >> rc;
    EXPECT_EQ(rc, 0) << scene;
    std::ifstream a(dir / (scene + "_one.jsonl")), b(dir / (scene + "_two.jsonl"));
    std::string la, lb;
    int lines = 0;
    while (std::getline(a, la)) {
      ASSERT_TRUE(std::getline(b, lb)) << scene << ": the split run has " << lines << " lines";
      auto ja = nlohmann::json::parse(la), jb = nlohmann::json::parse(lb);
      EXPECT_NEAR(ja["stamp"].get<double>(), jb["stamp"].get<double>(), 1e-9) << scene << " frame " << lines;
      for (auto* j : {&ja, &jb}) j->erase("latency_ms"), j->erase("stamp");
      EXPECT_EQ(json_difference(ja, jb, 1e-9), "") << scene << " frame " << lines << "\n" << ja << "\n" << jb;
      ++lines;
    }
    EXPECT_FALSE(std::getline(b, lb)) << scene << ": the split run has more lines";
    EXPECT_EQ(lines, 60) << scene;
  }
}

// What any ROS 2 subscriber sees from dds_sink: the result (frame, mode, the
// record as JSON), a MarkerArray (DELETEALL, then a box and the grasp points
// per object) and the organized cloud.
TEST(DdsSink, AResultMarkersAndTheCloudReachASubscriber) {
  loopback_config();
  const int domain = fresh_domain();
  const dds_entity_t p = dds_create_participant(static_cast<dds_domainid_t>(domain), nullptr, nullptr);
  ASSERT_GT(p, 0);
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(10));
  dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  auto reader = [&](const dds_topic_descriptor_t* desc, const char* name) {
    return dds_create_reader(p, dds_create_topic(p, desc, name, nullptr, nullptr), qos, nullptr);
  };
  const dds_entity_t results = reader(&graspflow_msgs_msg_dds__Result__desc, "rt/graspflow/result");
  const dds_entity_t markers = reader(&visualization_msgs_msg_dds__MarkerArray__desc, "rt/graspflow/markers");
  const dds_entity_t clouds = reader(&sensor_msgs_msg_dds__PointCloud2__desc, "rt/graspflow/cloud");
  dds_delete_qos(qos);
  ASSERT_GT(results, 0);
  const std::string yaml = "nodes:\n"
                           "  - {id: source, type: sim_source, params: {scene: " GRASPFLOW_SOURCE_DIR
                           "/configs/scenes/table_objects.yaml, frames: 5}}\n"
                           "  - {id: cloud, type: range_to_cloud, inputs: {depth: source/depth}}\n"
                           "  - {id: plane, type: ransac_plane, inputs: {cloud: cloud/cloud}}\n"
                           "  - {id: seg, type: plane_objects, inputs: {cloud: cloud/cloud, plane: plane/plane}}\n"
                           "  - {id: ros, type: dds_sink, inputs: {cloud: cloud/cloud, plane: plane/plane, objects: "
                           "seg/objects}, params: {publish: [result, cloud], domain: " +
                           std::to_string(domain) + ", wait_for_subscribers: 1}}\n";
  const RunResult run = run_graph(yaml);
  ASSERT_EQ(run.records.size(), 5u);
  // Everything was acknowledged before the run ended: it is all here now.
  std::vector<std::size_t> objects_per_frame;
  void* s[8] = {};
  dds_sample_info_t info[8];
  int got = 0;
  for (int tries = 0; got < 5 && tries < 100; ++tries) {
    const dds_return_t n = dds_take(results, s, info, 8, 8);
    for (dds_return_t i = 0; i < n; ++i) {
      if (!info[i].valid_data) continue;
      const auto* r = static_cast<const graspflow_msgs_msg_dds__Result_*>(s[i]);
      EXPECT_EQ(r->frame, static_cast<std::uint64_t>(got));
      const auto j = nlohmann::json::parse(r->json);
      EXPECT_EQ(j["frame"].get<int>(), got);
      EXPECT_STREQ(r->header.frame_id, "camera_depth_optical_frame");
      objects_per_frame.push_back(j["objects"].size());
      ++got;
    }
    if (n > 0) dds_return_loan(results, s, n);
    if (got < 5) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_EQ(got, 5);
  EXPECT_GT(objects_per_frame[0], 0u);
  int arrays = 0;
  const dds_return_t nm = dds_take(markers, s, info, 8, 8);
  for (dds_return_t i = 0; i < nm; ++i) {
    if (!info[i].valid_data) continue;
    const auto* a = static_cast<const visualization_msgs_msg_dds__MarkerArray_*>(s[i]);
    ASSERT_EQ(a->markers._length, 1 + 2 * objects_per_frame[static_cast<std::size_t>(arrays)]);
    EXPECT_EQ(a->markers._buffer[0].action, 3);  // DELETEALL
    if (a->markers._length > 1) {
      EXPECT_EQ(a->markers._buffer[1].type, 1);  // CUBE
      EXPECT_EQ(a->markers._buffer[2].type, 7);  // SPHERE_LIST
      EXPECT_EQ(a->markers._buffer[2].points._length, 2u);
    }
    ++arrays;
  }
  if (nm > 0) dds_return_loan(markers, s, nm);
  EXPECT_EQ(arrays, 5);
  const dds_return_t nc = dds_take(clouds, s, info, 8, 8);
  ASSERT_GT(nc, 0);
  const auto* c = static_cast<const sensor_msgs_msg_dds__PointCloud2_*>(s[0]);
  EXPECT_EQ(c->width * c->height, 160u * 120u);
  EXPECT_EQ(c->point_step, 12u);
  EXPECT_EQ(c->fields._length, 3u);
  EXPECT_EQ(c->data._length, 160u * 120u * 12u);
  dds_return_loan(clouds, s, nc);
  dds_delete(p);
}

}  // namespace
}  // namespace graspflow::test
