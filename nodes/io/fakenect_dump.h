// Kinect v1 raw depth and libfreenect's replay format (fakenect dumps).
//
// A Kinect v1 reports depth as 11-bit raw disparity codes. Metric depth is
//   z = 1 / (kRawOffset + kRawSlope * raw)   (metres; raw 2047: no depth)
// with the widely used calibration of Nicolas Burrus (ROS kinect_calibration):
// kRawOffset 3.3309495161 /m, kRawSlope -0.0030711016 /m per code. One code
// is |kRawSlope| z^2 of depth: 0.5 mm at 40 cm, 3.1 mm at 1 m, 49 mm at 4 m.
//
// A fakenect dump (libfreenect's fakenect/record.c and fakenect.c, the
// replay library shipped in Debian's libfreenect0.5 under
// /usr/lib/<arch>/fakenect/) is a folder with INDEX.txt listing one file per
// line, replayed in order, named "T-SECONDS-TIMESTAMP-rest":
//   d-...  depth: a one-line PGM header, then 640x480 uint16 raw codes
//          (little-endian, 614400 bytes): FREENECT_DEPTH_11BIT
//   a-...  the accelerometer: the 12 bytes of freenect_raw_tilt_state
//          (int16 x, y, z in counts, 819 per g; int8 tilt; int32 status)
//   r-...  colour (not written here)
// SECONDS paces the replay; TIMESTAMP is the device's clock.
#pragma once

#include <array>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

namespace graspflow::sources {

constexpr double kRawOffset = 3.3309495161;
constexpr double kRawSlope = -0.0030711016;
constexpr std::uint16_t kRawNoDepth = 2047;
constexpr int kKinectWidth = 640, kKinectHeight = 480;
constexpr double kCountsPerG = 819.0;  ///< FREENECT_COUNTS_PER_G
constexpr double kGravity = 9.80665;   ///< libfreenect's GRAVITY
/// The Kinect's accelerometer axes in the depth camera's frame (x right, y
/// down, z forward), row-major: standing level it reads +1 g on its y axis
/// (libfreenect's glview takes the roll from atan2(y, x) - 90 deg), which is
/// camera -y. diag(-1, -1, 1), as the TUM RGB-D benchmark's Kinect
/// recordings (tests/data/real_devset tum_fr1_xyz_desk: 2.5-6.3 deg off the
/// desk normal). The sign of x and z is that recording's, not measured here.
constexpr std::array<double, 9> kKinectImuToCamera{-1, 0, 0, 0, -1, 0, 0, 0, 1};
/// The device clock a dump's TIMESTAMP counts (ticks per second).
constexpr double kKinectClockHz = 60e6;

/// Metres of a raw code (0: no depth).
double depth_from_raw(std::uint16_t raw);
/// The raw code nearest to depth z (metres; kRawNoDepth for 0, non-finite or
/// beyond what 11 bits reach, the nearest code 0 below 0.30 m).
std::uint16_t raw_from_depth(double z);

/// Writes a fakenect dump, frame by frame.
class FakenectWriter {
 public:
  /// Creates `dir` (which must not hold an INDEX.txt already).
  FakenectWriter(const std::string& dir, double clock_hz);
  /// One frame at `stamp` (s): depth in metres (640x480, 0 = none), then its
  /// accelerometer reading in counts (x, y, z) unless `accel_counts` is empty.
  void add(double stamp, const std::vector<float>& depth, const std::vector<std::int16_t>& accel_counts);
  /// Flushes; throws when anything failed to write.
  void finish();

 private:
  void write_file(const std::string& name, const std::string& bytes);
  std::string dir_;
  double clock_hz_;
  std::ofstream index_;
};

/// What is wrong with the dump at `dir` ("" when fakenect can replay it):
/// INDEX.txt missing or empty, a line that names no file or a file of the
/// wrong size, no depth frame at all. fakenect itself exits the process on
/// a missing file; a source checks first. Names the file and line.
std::string fakenect_dump_problem(const std::string& dir);

}  // namespace graspflow::sources
