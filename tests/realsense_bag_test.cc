// realsense_bag_source and `record --format realsense`: a simulated sequence
// written as a RealSense .bag reads back as the TUM recording of the same
// sequence does (bit for bit) plus the gyroscope, and the same graph gives
// the same figures; bags in other shapes (32FC1, another topic, IMU at its own
// rate) read right; every bad bag is a clear error or fails only its frame.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "graspflow/graph.h"
#include "graspflow/testing.h"
#include "io/camera_model.h"
#include "io/realsense_bag.h"
#include "sim/record.h"
#include "sim/simulator.h"
#include "support/command.h"
#include "support/odd_bags.h"
#include "support/temp_path.h"

namespace graspflow::test {
namespace {

using ::testing::HasSubstr;
using namespace graspflow::sources;
namespace fs = std::filesystem;

const std::string kConfigs = GRASPFLOW_SOURCE_DIR "/configs";

fs::path fresh_dir(const std::string& name) { return graspflow::test::fresh_temp_dir("graspflow_bag_" + name); }

std::string error_of(const std::string& type, const std::string& params) {
  try {
    testing::NodeHarness dut(type, params);
    return "";
  } catch (const std::exception& e) {
    return e.what();
  }
}

TEST(RealsenseBag, RecordedSequenceReadsAsItsTumRecordingPlusTheGyroscope) {
  const auto dir = fresh_dir("roundtrip");
  RecordOptions o;
  o.scene = kConfigs + "/scenes/table_objects.yaml";
  o.frames = 8;
  o.seed = 4;
  o.out_dir = (dir / "tum").string();
  ASSERT_EQ(record_sequence(o), 8);
  o.format = "realsense";
  o.out_dir = (dir / "bag").string();
  ASSERT_EQ(record_sequence(o), 8);
  ASSERT_TRUE(fs::exists(dir / "bag" / "recording.bag"));
  EXPECT_EQ(reader_for((dir / "bag" / "recording.bag").string()), std::optional<std::string>("realsense_bag_source"));
  EXPECT_EQ(reader_for((dir / "bag").string()), std::optional<std::string>("realsense_bag_source"));
  EXPECT_EQ(reader_for((dir / "tum").string()), std::optional<std::string>("tum_source"));

  Scene scene = load_scene(o.scene);
  scene.frames = 8;
  const Simulator sim(scene, load_camera(scene.camera), 4);
  testing::NodeHarness tum("tum_source", "{path: '" + (dir / "tum").string() + "'}");
  testing::NodeHarness bag("realsense_bag_source", "{path: '" + (dir / "bag").string() + "'}");
  for (int i = 0; i < 8; ++i) {
    ASSERT_TRUE(tum.run());
    ASSERT_TRUE(bag.run());
    const auto* a = tum.output<DepthFrame>("depth");
    const auto* b = bag.output<DepthFrame>("depth");
    ASSERT_NE(a, nullptr);
    ASSERT_NE(b, nullptr);
    EXPECT_EQ(b->camera.width, a->camera.width);
    EXPECT_EQ(b->camera.height, a->camera.height);
    EXPECT_DOUBLE_EQ(b->camera.fx, a->camera.fx);
    EXPECT_DOUBLE_EQ(b->camera.cy, a->camera.cy);
    EXPECT_DOUBLE_EQ(b->camera.max_range, a->camera.max_range);
    EXPECT_DOUBLE_EQ(b->camera.noise.at(0.5), a->camera.noise.at(0.5));  // camera.yaml's model
    ASSERT_EQ(b->depth, a->depth) << "frame " << i;                      // the same quantisation
    EXPECT_EQ(b->flags, a->flags) << "frame " << i;
    const SimFrame expect = sim.frame(i);
    const auto* imu = bag.output<ImuSample>("imu");
    ASSERT_NE(imu, nullptr);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(imu->accel[k], expect.imu.accel[k], 1e-12);
      EXPECT_NEAR(imu->gyro[k], expect.imu.gyro[k], 1e-12);
    }
    EXPECT_TRUE(imu->has_gyro);
    EXPECT_EQ(imu->imu_to_camera, expect.imu.imu_to_camera);  // from camera.yaml
    EXPECT_NEAR(imu->stamp, expect.stamp, 1e-9);
    const auto* truth = bag.output<GroundTruth>("truth");
    ASSERT_NE(truth, nullptr);
    ASSERT_EQ(truth->objects.size(), expect.truth.objects.size());
    for (std::size_t k = 0; k < truth->objects.size(); ++k)
      EXPECT_NEAR(truth->objects[k].centroid[2], expect.truth.objects[k].centroid[2], 1e-12);
  }
  EXPECT_FALSE(tum.run());
  EXPECT_FALSE(bag.run());
}

TEST(RealsenseBag, PaperGraphGivesTheTumFiguresOnTheBag) {
  const auto dir = fresh_dir("eval");
  RecordOptions o;
  o.scene = kConfigs + "/scenes/eraser_topdown.yaml";
  o.frames = 40;
  o.out_dir = (dir / "tum").string();
  ASSERT_EQ(record_sequence(o), 40);
  o.format = "realsense";
  o.out_dir = (dir / "bag").string();
  ASSERT_EQ(record_sequence(o), 40);
  // `graspflow eval` of one of the two recordings: its report's totals.
  auto totals = [&](const std::string& name) {
    const fs::path report = dir / ("report_" + name);
    const CommandResult r = run_command(std::string(GRASPFLOW_CLI) + " --log-level warn eval " +
                                        GRASPFLOW_SOURCE_DIR "/graphs/paper.yaml --input " + (dir / name).string() +
                                        " --report " + report.string() +
                                        " --set overlay.enabled=false --set results.enabled=false");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    std::ifstream in((report / "report.json").string());
    return in ? nlohmann::json::parse(in)["total"] : nlohmann::json();
  };
  const nlohmann::json tum = totals("tum");
  const nlohmann::json bag = totals("bag");
  ASSERT_TRUE(tum.is_object() && bag.is_object());
  EXPECT_EQ(bag["frames"], tum["frames"]);
  EXPECT_EQ(bag["overall_accuracy"], tum["overall_accuracy"]);
  EXPECT_DOUBLE_EQ(bag["overall_accuracy"].get<double>(), 1.0);
  // Both carry the gyroscope (the bag's Gyro stream, the folder's
  // gyroscope.txt), which the tracker's filter turns its tracks by: the grasp
  // figures are the same within a hair (the bag's floats).
  EXPECT_NEAR(bag["grasp_error_mm"]["median"].get<double>(), tum["grasp_error_mm"]["median"].get<double>(), 0.05);
}

TEST(RealsenseBag, OtherEncodingsTopicsAndImuRatesReadRight) {
  const auto dir = fresh_dir("odd");
  OddBag o;
  o.encoding = "32FC1";
  o.depth_topic = "/device_1/sensor_3/Depth_2/image/data";
  o.camera_info = false;  // on another device: not this stream's
  o.frames = {{0.5, 0.6, 0, 0.7, 0.5, 0.5, 0.5, 0.5, -1, 0.5, 0.5, 0.5},
              {0.4, 0.4, 0.4, 0.4, 0.4, 0.4, 0.4, 0.4, 0.4, 0.4, 0.4, 0.4}};
  o.frame_dt = 0.1;
  // 200 Hz, offset by 1.2 ms: frame 0 (t 0) takes the sample at 1.2 ms,
  // frame 1 (t 0.1) the one at 101.2 ms; each sample's x is its stamp.
  for (int k = 0; k < 30; ++k) {
    const double t = 0.0012 + 0.005 * k;
    o.accel.push_back({t, t, -9.8, 0.1});
  }
  const std::string path = (dir / "odd.bag").string();
  write_odd_bag(path, o);
  // No camera_info: intrinsics are needed from somewhere.
  EXPECT_THAT(error_of("realsense_bag_source", "{path: '" + path + "'}"), HasSubstr("no camera_info"));
  {
    std::ofstream cam(dir / "camera.yaml");
    cam << "width: 4\nheight: 3\nfx: 3\nfy: 3\nmin_range: 0.2\nmax_range: 2\n";
  }
  testing::NodeHarness dut("realsense_bag_source", "{path: '" + path + "', max_imu_gap: 0.004}");
  ASSERT_TRUE(dut.run());
  const auto* d = dut.output<DepthFrame>("depth");
  ASSERT_NE(d, nullptr);
  EXPECT_FLOAT_EQ(d->depth[1], 0.6f);
  EXPECT_EQ(d->depth[2], 0.0f);
  EXPECT_EQ(d->flags[2], kPixelNoReturn);
  EXPECT_EQ(d->depth[8], 0.0f);  // a negative float is no depth
  EXPECT_DOUBLE_EQ(d->camera.cx, 1.5);  // cx, cy: the image centre
  EXPECT_DOUBLE_EQ(d->camera.min_range, 0.2);
  const auto* imu = dut.output<ImuSample>("imu");
  ASSERT_NE(imu, nullptr);
  EXPECT_NEAR(imu->accel[0], 0.0012, 1e-12);
  EXPECT_FALSE(imu->has_gyro);
  ASSERT_TRUE(dut.run());
  imu = dut.output<ImuSample>("imu");
  ASSERT_NE(imu, nullptr);
  EXPECT_NEAR(imu->accel[0], 0.1012, 1e-12);
  EXPECT_FALSE(dut.run());
  // A gap tighter than the samples' offset: no sample is the frame's.
  testing::NodeHarness tight("realsense_bag_source", "{path: '" + path + "', max_imu_gap: 0.001}");
  ASSERT_TRUE(tight.run());
  EXPECT_EQ(tight.output<ImuSample>("imu"), nullptr);
}

TEST(RealsenseBag, UnitsComeFromTheBag) {
  const auto dir = fresh_dir("units");
  OddBag o;
  o.units = 0.0001f;
  o.frames = {std::vector<double>(12, 5000)};
  write_odd_bag((dir / "a.bag").string(), o);
  testing::NodeHarness dut("realsense_bag_source", "{path: '" + (dir / "a.bag").string() + "'}");
  ASSERT_TRUE(dut.run());
  EXPECT_FLOAT_EQ(dut.output<DepthFrame>("depth")->depth[0], 0.5f);
  EXPECT_DOUBLE_EQ(dut.output<DepthFrame>("depth")->camera.fx, 3.0);
  // Without the option: librealsense's 1 mm.
  const auto dir2 = fresh_dir("nounits");
  o.depth_units = false;
  write_odd_bag((dir2 / "a.bag").string(), o);
  testing::NodeHarness mm("realsense_bag_source", "{path: '" + (dir2 / "a.bag").string() + "'}");
  ASSERT_TRUE(mm.run());
  EXPECT_FLOAT_EQ(mm.output<DepthFrame>("depth")->depth[0], 5.0f);
}

TEST(RealsenseBag, BadFramesFailAloneAndTheStreamGoesOn) {
  const auto dir = fresh_dir("badframes");
  auto frames_of = [](OddBag o) {
    o.frames = {std::vector<double>(12, 500), std::vector<double>(12, 600), std::vector<double>(12, 700)};
    return o;
  };
  OddBag cut = frames_of({});
  cut.short_frame = 1;
  write_odd_bag((dir / "cut.bag").string(), cut);
  testing::NodeHarness dut("realsense_bag_source", "{path: '" + (dir / "cut.bag").string() + "'}");
  ASSERT_TRUE(dut.run());
  try {
    dut.run();
    FAIL() << "a short image was read";
  } catch (const NodeError& e) {
    EXPECT_THAT(e.what(), HasSubstr("message 1"));
    EXPECT_THAT(e.what(), HasSubstr("bytes for 4x3"));
  }
  dut.clear();
  ASSERT_TRUE(dut.run());
  EXPECT_FLOAT_EQ(dut.output<DepthFrame>("depth")->depth[0], 0.7f);
  EXPECT_FALSE(dut.run());

  for (const auto& [enc, big, why] : std::vector<std::tuple<std::string, bool, std::string>>{
           {"rgb8", false, "encoding 'rgb8'"}, {"mono16", true, "big-endian"}}) {
    OddBag o = frames_of({});
    o.encoding = enc;
    o.bigendian = big;
    const std::string path = (dir / (enc + std::to_string(big) + ".bag")).string();
    write_odd_bag(path, o);
    testing::NodeHarness bad("realsense_bag_source", "{path: '" + path + "'}");
    try {
      bad.run();
      FAIL() << enc;
    } catch (const NodeError& e) {
      EXPECT_THAT(e.what(), HasSubstr(why));
      EXPECT_THAT(e.what(), HasSubstr(path));
    }
  }
}

TEST(RealsenseBag, BadBagsAreClearErrorsNamingTheFile) {
  const auto dir = fresh_dir("badbags");
  const std::string missing = (dir / "none.bag").string();
  EXPECT_THAT(error_of("realsense_bag_source", "{path: '" + missing + "'}"), HasSubstr("does not exist"));
  const std::string empty = (dir / "empty.bag").string();
  std::ofstream(empty).close();
  EXPECT_THAT(error_of("realsense_bag_source", "{path: '" + empty + "'}"), HasSubstr("not a readable ROS 1 bag"));
  const std::string junk = (dir / "junk.bag").string();
  {
    std::ofstream out(junk, std::ios::binary);
    for (int i = 0; i < 4096; ++i) out.put(static_cast<char>((i * 7919) & 0xff));
  }
  EXPECT_THAT(error_of("realsense_bag_source", "{path: '" + junk + "'}"), HasSubstr(junk));
  const std::string nodepth = (dir / "nodepth.bag").string();
  write_bag_without_depth(nodepth);
  const std::string e = error_of("realsense_bag_source", "{path: '" + nodepth + "'}");
  EXPECT_THAT(e, HasSubstr("no depth stream"));
  EXPECT_THAT(e, HasSubstr("/file_version (std_msgs/UInt32)"));  // what it has
  OddBag o;
  o.frames = {std::vector<double>(12, 500)};
  write_odd_bag((dir / "a.bag").string(), o);
  EXPECT_THAT(error_of("realsense_bag_source", "{path: '" + (dir / "a.bag").string() + "', depth_topic: /depth}"),
              HasSubstr("no sensor_msgs/Image topic '/depth'"));
  EXPECT_THAT(error_of("realsense_bag_source", "{path: '" + (dir / "a.bag").string() + "', imu_to_camera: [1, 0]}"),
              HasSubstr("imu_to_camera"));
  // A truncated bag: refused at open, or its frames fail alone; never a crash.
  const auto big = fresh_dir("truncated");
  RecordOptions r;
  r.scene = kConfigs + "/scenes/table_objects.yaml";
  r.frames = 6;
  r.format = "realsense";
  r.out_dir = (big / "rec").string();
  ASSERT_EQ(record_sequence(r), 6);
  const fs::path whole = big / "rec" / "recording.bag";
  const fs::path half = big / "half.bag";
  fs::copy_file(whole, half);
  fs::resize_file(half, fs::file_size(whole) / 2);
  try {
    testing::NodeHarness t("realsense_bag_source", "{path: '" + half.string() + "'}");
    int ok = 0;
    for (int i = 0; i < 10; ++i) {
      try {
        if (!t.run()) break;
        ++ok;
      } catch (const NodeError& err) {
        EXPECT_THAT(err.what(), HasSubstr(half.string()));
      }
    }
    EXPECT_LT(ok, 6);
  } catch (const ConfigError& err) {
    EXPECT_THAT(err.what(), HasSubstr(half.string()));
  }
  // Two bags in a folder: which one?
  fs::copy_file(dir / "a.bag", dir / "b.bag");
  EXPECT_THAT(error_of("realsense_bag_source", "{path: '" + dir.string() + "'}"), HasSubstr(".bag files in this folder"));
}

TEST(RealsenseBag, WriterNeverOverwrites) {
  const auto dir = fresh_dir("writer");
  const std::string path = (dir / "x.bag").string();
  std::ofstream(path) << "keep me";
  BagCamera c;
  c.width = 4;
  c.height = 3;
  c.fx = c.fy = 3;
  EXPECT_THROW(RealsenseBagWriter(path, c), std::runtime_error);
  std::ifstream in(path);
  std::string text;
  std::getline(in, text);
  EXPECT_EQ(text, "keep me");
}

}  // namespace
}  // namespace graspflow::test
