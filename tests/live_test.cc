// Live cameras without hardware: the Kinect v1's raw depth codes, the
// fakenect dump `graspflow record --format fakenect` writes, and the real
// freenect_source code replaying it through libfreenect's own replay library
// (fakenect), against the same scene recorded in the TUM layout.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "io/fakenect_dump.h"
#include "support/command.h"
#include "support/jsonl.h"
#include "support/temp_path.h"

namespace {

using ::testing::HasSubstr;
using graspflow::test::read_jsonl;
using graspflow::test::run_command;
using graspflow::test::temp_path;
namespace fs = std::filesystem;
using namespace graspflow::sources;

const std::string kSrc = GRASPFLOW_SOURCE_DIR;
const std::string kCli = GRASPFLOW_CLI;

fs::path fresh(const std::string& name) { return graspflow::test::fresh_temp_dir("graspflow_live_" + name); }


TEST(KinectRaw, CodesRoundTripWithinHalfAStep) {
  // One code is |slope| z^2 of depth: the round trip is off by at most half.
  for (double z = 0.31; z < 4.0; z += 0.0137) {
    const std::uint16_t raw = raw_from_depth(z);
    ASSERT_LT(raw, kRawNoDepth) << z;
    EXPECT_LE(std::abs(depth_from_raw(raw) - z), 0.5 * std::abs(kRawSlope) * z * z * 1.01) << z;
  }
  EXPECT_EQ(raw_from_depth(0.0), kRawNoDepth);
  EXPECT_EQ(raw_from_depth(std::nan("")), kRawNoDepth);
  EXPECT_EQ(raw_from_depth(1e9), kRawNoDepth);
  EXPECT_EQ(depth_from_raw(kRawNoDepth), 0.0);
  EXPECT_NEAR(depth_from_raw(0), 1.0 / kRawOffset, 1e-12);  // the nearest code: 0.30 m
}

TEST(FakenectDump, ProblemsNameTheFileAndLine) {
  const fs::path dir = fresh("bad_dump");
  EXPECT_THAT(fakenect_dump_problem(dir.string()), HasSubstr("INDEX.txt: missing"));
  std::ofstream(dir / "INDEX.txt") << "d-0.000000-0-depth.pgm\n";
  EXPECT_THAT(fakenect_dump_problem(dir.string()), HasSubstr("INDEX.txt:1: " + (dir / "d-0.000000-0-depth.pgm").string() + " is missing"));
  std::ofstream(dir / "d-0.000000-0-depth.pgm") << "P5 640 480 65535\nshort";
  EXPECT_THAT(fakenect_dump_problem(dir.string()), HasSubstr("is not a 640x480 11-bit depth frame"));
  std::ofstream(dir / "INDEX.txt") << "../etc/passwd\n";
  EXPECT_THAT(fakenect_dump_problem(dir.string()), HasSubstr("INDEX.txt:1: '../etc/passwd' is not a fakenect file name"));
  // A good one: what the writer makes.
  const fs::path good = fresh("good_dump") / "dump";
  FakenectWriter w(good.string(), kKinectClockHz);
  w.add(0.0, std::vector<float>(640 * 480, 0.8f), {0, 819, 0});
  w.finish();
  EXPECT_EQ(fakenect_dump_problem(good.string()), "");
  EXPECT_THROW(FakenectWriter(good.string(), kKinectClockHz), std::runtime_error);  // never over a dump
}

#if defined(GRASPFLOW_FAKENECT_DIR) && defined(GRASPFLOW_HAVE_FREENECT)
// The environment that makes freenect_source load fakenect instead of libfreenect.
std::string fakenect_env(const fs::path& dump) {
  return "FAKENECT_PATH='" + dump.string() + "' LD_LIBRARY_PATH='" + GRASPFLOW_FAKENECT_DIR + "' ";
}

TEST(Freenect, ReplaysADumpThroughLibfreenectsFakenectAsTheRecordingReadsIt) {
  // One simulated approach through a Kinect v1 model, written twice: as a
  // fakenect dump (11-bit codes, accelerometer in counts) and in the TUM
  // layout. graphs/live.yaml reads the dump through the real freenect_source
  // code and fakenect; graphs/paper.yaml reads the TUM folder.
  const fs::path dir = fresh("replay");
  const std::string scene = kSrc + "/configs/scenes/table_objects.yaml";
  const std::string camera = kSrc + "/configs/cameras/kinect_v1.yaml";
  for (const char* format : {"fakenect", "tum"}) {
    const auto r = run_command(kCli + " --log-level warn record " + scene + " --camera " + camera +
                               " --every 12 --seed 5 --format " + format + " --out " +
                               (dir / format).string());
    ASSERT_EQ(r.exit_code, 0) << r.output;
  }
  ASSERT_TRUE(fs::exists(dir / "fakenect" / "INDEX.txt"));
  // Every frame, in order: the block policy for the comparison (live.yaml
  // takes the latest frame, as a live camera needs).
  std::ofstream(dir / "live_block.yaml") << "base: " << kSrc << "/graphs/live.yaml\n"
                                         << "execution: {policy: block}\n";
  const auto live = run_command("cd '" + dir.string() + "' && " + fakenect_env(dir / "fakenect") + kCli +
                                " --log-level warn run live_block.yaml --set overlay.every=1000 --output " +
                                (dir / "live.jsonl").string());
  ASSERT_EQ(live.exit_code, 0) << live.output;
  const auto tum = run_command("cd '" + dir.string() + "' && " + kCli + " --log-level warn run " + kSrc +
                               "/graphs/paper.yaml --set overlay.every=1000 --input " + (dir / "tum").string() +
                               " --output " + (dir / "tum.jsonl").string());
  ASSERT_EQ(tum.exit_code, 0) << tum.output;
  const auto a = read_jsonl(dir / "live.jsonl"), b = read_jsonl(dir / "tum.jsonl");
  ASSERT_EQ(a.size(), 10u);  // 120 frames, every 12th
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    SCOPED_TRACE("frame " + std::to_string(i));
    // Stamps from the device clock (60 MHz ticks in the dump's names).
    EXPECT_NEAR(a[i]["stamp"].get<double>(), b[i]["stamp"].get<double>(), 1e-6);
    EXPECT_EQ(a[i]["mode"], "tabletop");
    EXPECT_EQ(a[i]["mode"], b[i]["mode"]);
    // Gravity from the Kinect's accelerometer (counts, its own axes): the
    // table is horizontal, as with the recording's specific force.
    EXPECT_EQ(a[i]["plane"]["orientation"], "horizontal");
    // The same table to within the 11-bit codes' step (2.3 mm at 0.87 m).
    EXPECT_NEAR(a[i]["plane"]["d"].get<double>(), b[i]["plane"]["d"].get<double>(), 0.004);
    EXPECT_EQ(a[i]["objects"].size(), b[i]["objects"].size());
  }
}

TEST(Freenect, ABadDumpIsAnErrorNamingItNotAnExitInsideFakenect) {
  const fs::path dir = fresh("bad_replay");
  fs::create_directories(dir / "empty");
  const auto r = run_command("cd '" + dir.string() + "' && " + fakenect_env(dir / "empty") + kCli + " run " +
                             kSrc + "/graphs/live.yaml --output " + (dir / "out.jsonl").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("source 'source': freenect_source: FAKENECT_PATH: "));
  EXPECT_THAT(r.output, HasSubstr("INDEX.txt: missing"));
}
#endif

#ifdef GRASPFLOW_HAVE_FREENECT
TEST(Freenect, NoCameraIsAClearErrorAndExitCode1) {
  // The real libfreenect, no Kinect on this machine: the run stops at the
  // first pull with what to check, and writes no result file.
  const fs::path dir = fresh("no_camera");
  const auto r = run_command("cd '" + dir.string() + "' && env -u FAKENECT_PATH " + kCli + " run " + kSrc +
                             "/graphs/live.yaml --output " + (dir / "out.jsonl").string());
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_THAT(r.output, HasSubstr("freenect_source: "));
  EXPECT_THAT(r.output, HasSubstr("plugged in"));
  // `devices` says the same: none connected (exit 0), or libfreenect cannot
  // reach USB at all here (exit 1, with what to check).
  const auto d = run_command("env -u FAKENECT_PATH " + kCli + " devices");
  if (d.exit_code == 0) {
    EXPECT_THAT(d.output, HasSubstr("no camera connected"));
  } else {
    EXPECT_EQ(d.exit_code, 1) << d.output;
    EXPECT_THAT(d.output, HasSubstr("plugged in"));
  }
}
#endif

}  // namespace
