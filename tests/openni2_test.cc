// openni2_source through the real OpenNI2 library, without hardware: a
// replay driver of the tests' own (support/oni_replay_driver.cc) makes a TUM
// recording a live device, OpenNI2's own Recorder writes it to an .oni file
// (support/oni_record.cc), and OpenNI2's file driver (OniFile, Debian's
// libopenni2-0) plays that file to openni2_source.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <yaml-cpp/yaml.h>
#include <string>
#include <vector>

#include "graspflow/graph.h"
#include "support/command.h"
#include "support/jsonl.h"
#include "support/temp_path.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using graspflow::test::read_jsonl;
using graspflow::test::run_command;
using graspflow::test::temp_path;

const std::string kCli = GRASPFLOW_CLI;
const std::string kSrc = GRASPFLOW_SOURCE_DIR;

fs::path fresh(const std::string& name) { return graspflow::test::fresh_temp_dir("graspflow_openni2_" + name); }


// A folder holding a copy of libOpenNI2 with OpenNI2/Drivers/ beside it
// holding the replay driver and OpenNI2's file driver: OpenNI2 looks for
// drivers beside the library it was loaded from. The prefix for a command
// that runs on it.
std::string replay_env(const fs::path& dir, const fs::path& recording) {
  const fs::path lib = dir / "openni2";
  fs::create_directories(lib / "OpenNI2" / "Drivers");
  fs::copy_file(GRASPFLOW_OPENNI2_LIBRARY, lib / "libOpenNI2.so.0", fs::copy_options::overwrite_existing);
  fs::copy_file(GRASPFLOW_ONI_REPLAY_DRIVER, lib / "OpenNI2" / "Drivers" / "libgraspflow_oni_replay.so.0",
                fs::copy_options::overwrite_existing);
  // OpenNI2's own file driver too: the recorder reads back what it wrote.
  const fs::path drivers = fs::path(GRASPFLOW_OPENNI2_LIBRARY).parent_path() / "OpenNI2" / "Drivers";
  fs::copy_file(drivers / "libOniFile.so.0", lib / "OpenNI2" / "Drivers" / "libOniFile.so.0",
                fs::copy_options::overwrite_existing);
  return "GRASPFLOW_ONI_REPLAY='" + recording.string() + "' LD_LIBRARY_PATH='" + lib.string() + "' ";
}

TEST(Openni2, AnOniRecordingReadsAsTheRecordingItWasMadeFrom) {
  const fs::path dir = fresh("oni");
  const auto rec = run_command(kCli + " --log-level warn record " + kSrc +
                               "/configs/scenes/table_objects.yaml --every 6 --seed 3 --out " + (dir / "tum").string());
  ASSERT_EQ(rec.exit_code, 0) << rec.output;
  std::size_t frames = 0;
  {
    std::ifstream in(dir / "tum" / "depth.txt");
    for (std::string line; std::getline(in, line);) frames += !line.empty() && line[0] != '#';
  }
  ASSERT_EQ(frames, 20u);
  // The replay device through OpenNI2's Recorder: every frame into the file.
  fs::create_directories(dir / "oni");
  const auto record = run_command(replay_env(dir, dir / "tum") + GRASPFLOW_ONI_RECORD + " " +
                                  (dir / "oni" / "walk.oni").string() + " " + std::to_string(frames));
  ASSERT_EQ(record.exit_code, 0) << record.output;
  ASSERT_GT(fs::file_size(dir / "oni" / "walk.oni"), 0u);
  // Gravity and intrinsics beside the file, as a user keeps them.
  fs::copy_file(dir / "tum" / "accelerometer.txt", dir / "oni" / "accelerometer.txt");
  fs::copy_file(dir / "tum" / "camera.yaml", dir / "oni" / "camera.yaml");
  // A recording paces itself only when played at its recorded rate (a
  // device always: SourceNode::paces_itself).
  auto paced = [&](const std::string& extra) {
    return graspflow::Graph::from_string("nodes:\n  - {id: source, type: openni2_source, params: {path: '" +
                                         (dir / "oni" / "walk.oni").string() + "'" + extra + "}}\n")
        .source_paces_itself();
  };
  EXPECT_FALSE(paced(""));
  EXPECT_TRUE(paced(", realtime: true"));
  const auto oni = run_command("cd '" + dir.string() + "' && " + kCli + " --log-level warn run " + kSrc +
                               "/graphs/paper.yaml --set overlay.every=1000 --input " +
                               (dir / "oni" / "walk.oni").string() + " --output " + (dir / "oni.jsonl").string());
  ASSERT_EQ(oni.exit_code, 0) << oni.output;
  const auto tum = run_command("cd '" + dir.string() + "' && " + kCli + " --log-level warn run " + kSrc +
                               "/graphs/paper.yaml --set overlay.every=1000 --input " + (dir / "tum").string() +
                               " --output " + (dir / "tum.jsonl").string());
  ASSERT_EQ(tum.exit_code, 0) << tum.output;
  const auto a = read_jsonl(dir / "oni.jsonl"), b = read_jsonl(dir / "tum.jsonl");
  ASSERT_EQ(a.size(), frames);  // every frame, in order (manual playback)
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    // The device's microsecond stamps.
    EXPECT_NEAR(a[i]["stamp"].get<double>(), b[i]["stamp"].get<double>(), 1e-6);
    EXPECT_EQ(a[i]["mode"], b[i]["mode"]);
    EXPECT_EQ(a[i]["outcome"], b[i]["outcome"]);
    // 100 um units hold TUM's 0.2 mm steps exactly: the same depth, so the
    // same plane and objects.
    ASSERT_EQ(a[i]["plane"].is_null(), b[i]["plane"].is_null());
    if (!a[i]["plane"].is_null()) {
      EXPECT_NEAR(a[i]["plane"]["d"].get<double>(), b[i]["plane"]["d"].get<double>(), 1e-9);
      EXPECT_EQ(a[i]["plane"]["inliers"], b[i]["plane"]["inliers"]);
    }
    ASSERT_EQ(a[i]["objects"].size(), b[i]["objects"].size());
    for (std::size_t k = 0; k < a[i]["objects"].size(); ++k)
      EXPECT_EQ(a[i]["objects"][k]["points"], b[i]["objects"][k]["points"]);
  }
}

TEST(Openni2, TheReplayDeviceStreamsLiveWithItsStampsAndIsListed) {
  // The live path: OpenNI2 enumerates the replay driver's device, the
  // source opens it and reads frames as they come (the latest policy of a
  // live camera), stamped by the device.
  const fs::path dir = fresh("live");
  const auto rec = run_command(kCli + " --log-level warn record " + kSrc +
                               "/configs/scenes/table_objects.yaml --every 3 --seed 2 --out " + (dir / "tum").string());
  ASSERT_EQ(rec.exit_code, 0) << rec.output;
  const std::string env = replay_env(dir, dir / "tum");
  const auto devices = run_command(env + kCli + " devices");
  ASSERT_EQ(devices.exit_code, 0) << devices.output;
  EXPECT_THAT(devices.output, HasSubstr("openni2_source path openni2:graspflow-replay:" + (dir / "tum").string() +
                                        ": graspflow TUM recording replay (OpenNI2)"));
  // The recording's accelerometer, its axes and the simulated camera's file.
  const YAML::Node cam = YAML::LoadFile((dir / "tum" / "camera.yaml").string());
  std::ofstream(dir / "live.yaml") << "base: " << kSrc << "/graphs/live_openni2.yaml\n"
                                   << "set: {source.accelerometer: '" << (dir / "tum" / "accelerometer.txt").string()
                                   << "', source.camera: '" << kSrc << "/configs/cameras/camboard_nano.yaml"
                                   << "', source.imu_to_camera: " << YAML::Dump(cam["imu_to_camera"])
                                   << ", source.timeout_s: 1.0}\n";
  const auto live = run_command("cd '" + dir.string() + "' && " + env + kCli +
                                " --log-level warn run live.yaml --set overlay.every=1000 --output " +
                                (dir / "live.jsonl").string());
  // The replay's 40 frames end: after timeout_s without a frame the device
  // is gone, which is a runtime failure (exit 1) naming it; every frame read
  // before is in the output.
  EXPECT_EQ(live.exit_code, 1) << live.output;
  EXPECT_THAT(live.output, HasSubstr("openni2_source: no depth frame from the first OpenNI2 device for 1 s"));
  const auto a = read_jsonl(dir / "live.jsonl");
  ASSERT_GE(a.size(), 10u);
  double last = -1;
  for (const auto& line : a) {
    EXPECT_GT(line["stamp"].get<double>(), last);
    last = line["stamp"].get<double>();
    EXPECT_EQ(line["mode"], "tabletop");
  }
}

TEST(Openni2, NoDeviceIsAClearErrorAndExitCode1) {
  // The real OpenNI2 with its Debian drivers and no camera on this machine.
  const fs::path dir = fresh("none");
  const auto r = run_command("cd '" + dir.string() + "' && " + kCli + " run " + kSrc +
                             "/graphs/live_openni2.yaml --output " + (dir / "out.jsonl").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("openni2_source: no OpenNI2 device connected: check that the camera is plugged in"));
  EXPECT_TRUE(read_jsonl(dir / "out.jsonl").empty());
}

TEST(Openni2, BadRecordingsAndParametersAreErrorsNamingThem) {
  const fs::path dir = fresh("bad");
  std::ofstream(dir / "junk.oni") << "not an OpenNI2 recording";
  const auto junk = run_command("cd '" + dir.string() + "' && " + kCli + " run " + kSrc + "/graphs/paper.yaml --input " +
                                (dir / "junk.oni").string() + " --output " + (dir / "out.jsonl").string());
  EXPECT_EQ(junk.exit_code, 1) << junk.output;
  EXPECT_THAT(junk.output, HasSubstr("openni2_source: cannot open the recording " + (dir / "junk.oni").string()));
  const auto accel = run_command(kCli + " validate " + kSrc + "/graphs/live_openni2.yaml --set 'source.accel=[0, 0, 0]'");
  EXPECT_EQ(accel.exit_code, 2) << accel.output;
  EXPECT_THAT(accel.output, HasSubstr("accel [0, 0, 0] has magnitude 0 m/s^2"));
}

}  // namespace
