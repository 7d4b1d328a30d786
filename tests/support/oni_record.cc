// Records an OpenNI2 device's depth stream to an .oni file with OpenNI2's
// own Recorder (the tests run it over the replay driver, oni_replay_driver.cc):
//
//   graspflow_oni_record OUT.oni FRAMES [URI]
//
// Opens URI (default: the first device), records until the stream has
// delivered frame index FRAMES (the replay driver numbers frames from 1),
// then stops. Exit 0 when the file holds all FRAMES frames, 1 with the
// reason otherwise.
#include <OpenNI.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>

namespace {

int fail(const char* what) {
  std::fprintf(stderr, "graspflow_oni_record: %s: %s\n", what, openni::OpenNI::getExtendedError());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: graspflow_oni_record OUT.oni FRAMES [URI]\n");
    return 2;
  }
  const int frames = std::atoi(argv[2]);
  if (openni::OpenNI::initialize() != openni::STATUS_OK) return fail("OpenNI2 does not start");
  int status = 0;
  {
    openni::Device device;
    openni::VideoStream depth;
    openni::Recorder recorder;
    if (device.open(argc > 3 ? argv[3] : openni::ANY_DEVICE) != openni::STATUS_OK) {
      status = fail("cannot open the device");
    } else if (depth.create(device, openni::SENSOR_DEPTH) != openni::STATUS_OK) {
      status = fail("no depth stream");
    } else if (recorder.create(argv[1]) != openni::STATUS_OK || recorder.attach(depth, false) != openni::STATUS_OK) {
      status = fail("cannot record to the file");
    } else if (recorder.start() != openni::STATUS_OK || depth.start() != openni::STATUS_OK) {
      status = fail("cannot start");
    } else {
      int last = 0;
      const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
      openni::VideoStream* streams[] = {&depth};
      while (last < frames && std::chrono::steady_clock::now() < give_up) {
        int ready = -1;
        if (openni::OpenNI::waitForAnyStream(streams, 1, &ready, 2000) != openni::STATUS_OK) break;
        openni::VideoFrameRef f;
        if (depth.readFrame(&f) == openni::STATUS_OK) last = f.getFrameIndex();
      }
      if (last < frames) {
        std::fprintf(stderr, "graspflow_oni_record: the stream stopped at frame %d of %d\n", last, frames);
        status = 1;
      }
      // The stream first: stopping it waits for the driver's thread, which
      // has handed every frame to the Recorder's queue; the Recorder then
      // writes what it queued before it ends.
      depth.stop();
      recorder.stop();
    }
    recorder.destroy();
    depth.destroy();
    device.close();
  }
  if (status == 0) {
    // What was written: every frame, or say so.
    openni::Device file;
    openni::VideoStream played;
    int written = -1;
    if (file.open(argv[1]) == openni::STATUS_OK && played.create(file, openni::SENSOR_DEPTH) == openni::STATUS_OK)
      written = file.getPlaybackControl()->getNumberOfFrames(played);
    if (written != frames) {
      std::fprintf(stderr, "graspflow_oni_record: %s holds %d of the %d frames\n", argv[1], written, frames);
      status = 1;
    }
    played.destroy();
    file.close();
  }
  // No OpenNI::shutdown(): it unloads the drivers and, when a driver's
  // thread does not end within its timeout (seen under load), cancels it
  // inside the unloaded library, which crashes the process (as
  // openni2_source, this program keeps OpenNI2 loaded until it exits).
  return status;
}
