// One-way latency of a depth frame through dds_sink's writers and
// dds_source's reader (sensor_msgs/Image 32FC1 + CameraInfo over Cyclone
// DDS), publisher and subscriber in two processes on this machine, over
// loopback only. Each frame is stamped with the wall clock when it is
// written; the subscriber takes it, decodes it into a DepthFrame and
// subtracts. Prints median / p95 / max per image size and round, and the
// median of the round medians.
//
//   build/bench/dds_latency_bench [--frames 300] [--rounds 5] [--rate 60]
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "dds/dds_bridge.h"

namespace {

using graspflow::CameraIntrinsics;
using graspflow::DepthFrame;
namespace dds = graspflow::dds;

double wall_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

// The subscriber: every latency (ms) written to `fd` as doubles, then exit.
int subscribe(int domain, int frames, int fd) {
  dds::CameraReader::Options o;
  o.domain = domain;
  o.depth_topic = "/bench/depth/image_raw";
  o.info_topic = "/bench/depth/camera_info";
  dds::CameraReader reader(o);
  std::vector<double> ms;
  while (static_cast<int>(ms.size()) < frames) {
    auto f = reader.next(30.0);
    if (!f) break;
    ms.push_back(1000.0 * (wall_now() - f->stamp));
  }
  const auto bytes = static_cast<ssize_t>(ms.size() * sizeof(double));
  if (write(fd, ms.data(), static_cast<std::size_t>(bytes)) != bytes) return 1;
  return static_cast<int>(ms.size()) == frames ? 0 : 2;
}

}  // namespace

int main(int argc, char** argv) {
  // The subscriber process (re-executed: a forked copy of a process with DDS
  // threads running is not usable).
  if (argc == 5 && std::string(argv[1]) == "--subscribe")
    return subscribe(std::atoi(argv[2]), std::atoi(argv[3]), std::atoi(argv[4]));
  int frames = 300, rounds = 5;
  double rate = 60;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i];
    if (a == "--frames") frames = std::atoi(argv[i + 1]);
    else if (a == "--rounds") rounds = std::atoi(argv[i + 1]);
    else if (a == "--rate") rate = std::atof(argv[i + 1]);
  }
  // Loopback only, unicast discovery (as the tests).
  const std::string config = GRASPFLOW_SOURCE_DIR "/configs/dds/loopback.xml";
  setenv("CYCLONEDDS_URI", ("file://" + config).c_str(), 1);
  struct Size {
    int w, h;
    const char* name;
  };
  const Size sizes[] = {{160, 120, "160x120 (CamBoard Nano)"}, {640, 480, "640x480 (Kinect, RealSense)"}};
  std::printf("dds_latency_bench: %d frames per round at %.0f Hz, %d rounds, reliable QoS, loopback\n", frames, rate,
              rounds);
  int failed = 0;
  int domain = 100 + getpid() % 100;
  for (const Size& s : sizes) {
    std::vector<double> medians;
    for (int r = 0; r < rounds; ++r, ++domain) {
      int fds[2];
      if (pipe(fds) != 0) return 1;
      const pid_t child = fork();
      if (child == 0) {
        close(fds[0]);
        const std::string d = std::to_string(domain), n = std::to_string(frames), fd = std::to_string(fds[1]);
        execl("/proc/self/exe", argv[0], "--subscribe", d.c_str(), n.c_str(), fd.c_str(), static_cast<char*>(nullptr));
        _exit(3);
      }
      close(fds[1]);
      {
        dds::Writers out(domain, dds::Qos::kReliable,
                         {"/bench/depth/image_raw", "/bench/depth/camera_info", "", "", "", ""}, "bench");
        out.prepare(true, false, false, false);
        while (out.matched() < 1) std::this_thread::sleep_for(std::chrono::milliseconds(5));
        DepthFrame f;
        f.camera = CameraIntrinsics{s.w, s.h, 500.0, 500.0, s.w / 2.0, s.h / 2.0, 0.05, 5.0, {}};
        f.depth.assign(static_cast<std::size_t>(s.w) * s.h, 0.0f);
        for (std::size_t i = 0; i < f.depth.size(); ++i) f.depth[i] = 0.3f + 0.0001f * static_cast<float>(i % 5000);
        const auto period = std::chrono::duration<double>(1.0 / rate);
        auto next = std::chrono::steady_clock::now();
        for (int k = 0; k < frames; ++k) {
          std::this_thread::sleep_until(next);
          next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
          out.depth(f, wall_now());
        }
        out.wait_for_acks(10);
      }
      std::vector<double> ms(static_cast<std::size_t>(frames));
      std::size_t got = 0;
      for (;;) {
        const ssize_t n = read(fds[0], reinterpret_cast<char*>(ms.data()) + got,
                               ms.size() * sizeof(double) - got);
        if (n <= 0) break;
        got += static_cast<std::size_t>(n);
      }
      close(fds[0]);
      int status = 0;
      waitpid(child, &status, 0);
      ms.resize(got / sizeof(double));
      const bool ok = WIFEXITED(status) && WEXITSTATUS(status) == 0;
      failed += ok ? 0 : 1;
      std::printf("  %-28s round %d: %zu/%d frames, latency ms median %.3f  p95 %.3f  max %.3f%s\n", s.name, r + 1,
                  ms.size(), frames, quantile(ms, 0.5), quantile(ms, 0.95), quantile(ms, 1.0),
                  ok ? "" : "  (FRAMES LOST)");
      medians.push_back(quantile(ms, 0.5));
    }
    std::printf("%-28s median of %d round medians: %.3f ms\n", s.name, rounds, quantile(medians, 0.5));
  }
  return failed == 0 ? 0 : 1;
}
