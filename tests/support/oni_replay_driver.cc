// An OpenNI2 device driver for the tests: it plays a TUM-layout recording as
// a live depth camera, so the real OpenNI2 library (device enumeration,
// streams, its Recorder writing .oni files) runs without hardware.
//
// OpenNI2 loads every driver in the folder OpenNI2/Drivers beside the
// libOpenNI2.so it was loaded from (Debian's /etc/openni2/OpenNI.ini sets no
// other): the tests put a copy of the library and this driver in a temporary
// folder and run with LD_LIBRARY_PATH pointing there.
//
// GRASPFLOW_ONI_REPLAY=DIR announces one device, URI "graspflow-replay:DIR":
// a 100-um depth stream (PIXEL_FORMAT_DEPTH_100_UM, exact for TUM's 1/5000 m
// units) at the recording's size, the fields of view from its fx, fy, each
// frame stamped with its depth.txt time in microseconds and delivered at its
// time after the stream started (the first 0.5 s after the start). The recording is read when the device
// opens; a bad one fails the open, with the reason in OpenNI2's log.
#include <Driver/OniDriverAPI.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "io/png16.h"
#include "io/tum_sequence.h"

namespace {

using graspflow::sources::TumSequence;

constexpr const char* kScheme = "graspflow-replay:";

// The one video mode of the replay's depth stream: the recording's size in
// 100 um units.
OniVideoMode depth_mode(const TumSequence& seq) {
  OniVideoMode m{};
  m.pixelFormat = ONI_PIXEL_FORMAT_DEPTH_100_UM;
  m.resolutionX = seq.camera.width;
  m.resolutionY = seq.camera.height;
  m.fps = 30;
  return m;
}

class ReplayStream final : public oni::driver::StreamBase {
 public:
  explicit ReplayStream(std::shared_ptr<const TumSequence> seq) : seq_(std::move(seq)), mode_(depth_mode(*seq_)) {}
  ~ReplayStream() override { stop(); }

  OniStatus start() override {
    if (thread_.joinable()) return ONI_STATUS_OK;
    stop_ = false;
    thread_ = std::thread([this] { play(); });
    return ONI_STATUS_OK;
  }
  void stop() override {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }

  OniBool isPropertySupported(int id) override {
    switch (id) {
      case ONI_STREAM_PROPERTY_VIDEO_MODE:
      case ONI_STREAM_PROPERTY_CROPPING:
      case ONI_STREAM_PROPERTY_HORIZONTAL_FOV:
      case ONI_STREAM_PROPERTY_VERTICAL_FOV:
      case ONI_STREAM_PROPERTY_MIN_VALUE:
      case ONI_STREAM_PROPERTY_MAX_VALUE:
      case ONI_STREAM_PROPERTY_STRIDE:
      case ONI_STREAM_PROPERTY_MIRRORING: return TRUE;
      default: return FALSE;
    }
  }
  OniStatus getProperty(int id, void* data, int* size) override {
    switch (id) {
      case ONI_STREAM_PROPERTY_VIDEO_MODE: return put(mode_, data, size);
      // OpenNI2's Recorder writes what the stream reports; its file player
      // drops every frame of a stream whose recording lacks the cropping.
      case ONI_STREAM_PROPERTY_CROPPING: return put(OniCropping{FALSE, 0, 0, mode_.resolutionX, mode_.resolutionY}, data, size);
      case ONI_STREAM_PROPERTY_HORIZONTAL_FOV:
        return put(static_cast<float>(2 * std::atan(seq_->camera.width / (2 * seq_->camera.fx))), data, size);
      case ONI_STREAM_PROPERTY_VERTICAL_FOV:
        return put(static_cast<float>(2 * std::atan(seq_->camera.height / (2 * seq_->camera.fy))), data, size);
      case ONI_STREAM_PROPERTY_MIN_VALUE: return put(0, data, size);
      case ONI_STREAM_PROPERTY_MAX_VALUE: return put(65535, data, size);
      case ONI_STREAM_PROPERTY_STRIDE: return put(seq_->camera.width * 2, data, size);
      case ONI_STREAM_PROPERTY_MIRRORING: return put(OniBool{FALSE}, data, size);
      default: return ONI_STATUS_NOT_SUPPORTED;
    }
  }
  OniStatus setProperty(int id, const void* data, int size) override {
    // The recording is what it is: only the values it has are accepted.
    if (id == ONI_STREAM_PROPERTY_MIRRORING && size == sizeof(OniBool))
      return *static_cast<const OniBool*>(data) ? ONI_STATUS_NOT_SUPPORTED : ONI_STATUS_OK;
    if (id == ONI_STREAM_PROPERTY_CROPPING && size == sizeof(OniCropping))
      return static_cast<const OniCropping*>(data)->enabled ? ONI_STATUS_NOT_SUPPORTED : ONI_STATUS_OK;
    if (id == ONI_STREAM_PROPERTY_VIDEO_MODE && size == sizeof(OniVideoMode)) {
      const auto* m = static_cast<const OniVideoMode*>(data);
      return m->resolutionX == mode_.resolutionX && m->resolutionY == mode_.resolutionY &&
                     m->pixelFormat == mode_.pixelFormat
                 ? ONI_STATUS_OK
                 : ONI_STATUS_NOT_SUPPORTED;
    }
    return ONI_STATUS_NOT_SUPPORTED;
  }
  int getRequiredFrameSize() override { return mode_.resolutionX * mode_.resolutionY * 2; }

 private:
  template <class T>
  static OniStatus put(const T& value, void* data, int* size) {
    if (*size < static_cast<int>(sizeof(T))) return ONI_STATUS_BAD_PARAMETER;
    std::memcpy(data, &value, sizeof(T));
    *size = sizeof(T);
    return ONI_STATUS_OK;
  }

  void play() {
    // A camera takes a moment to send its first frame; so does this one
    // (OpenNI2's Recorder starts on its own thread and refuses frames until
    // it has).
    const auto start = std::chrono::steady_clock::now() + std::chrono::milliseconds(500);
    const double first = seq_->depth.front().stamp;
    const double scale = 10000.0 / seq_->depth_scale;
    for (std::size_t i = 0; i < seq_->depth.size() && !stop_; ++i) {
      const auto due = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                   std::chrono::duration<double>(seq_->depth[i].stamp - first));
      while (!stop_ && std::chrono::steady_clock::now() < due) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      if (stop_) break;
      graspflow::sources::Gray16Image img;
      try {
        img = graspflow::sources::read_png16(seq_->dir + "/" + seq_->depth[i].png);
      } catch (const std::exception&) {
        continue;  // a frame the recording cannot give is a frame the camera did not send
      }
      if (img.width != mode_.resolutionX || img.height != mode_.resolutionY) continue;
      OniFrame* frame = getServices().acquireFrame();
      if (frame == nullptr) continue;
      auto* out = static_cast<std::uint16_t*>(frame->data);
      for (std::size_t k = 0; k < img.pixels.size(); ++k)
        out[k] = static_cast<std::uint16_t>(std::lround(std::min(65535.0, img.pixels[k] * scale)));
      frame->dataSize = getRequiredFrameSize();
      frame->sensorType = ONI_SENSOR_DEPTH;
      frame->timestamp = static_cast<std::uint64_t>(std::llround(seq_->depth[i].stamp * 1e6));
      frame->frameIndex = static_cast<int>(i) + 1;
      frame->width = mode_.resolutionX;
      frame->height = mode_.resolutionY;
      frame->videoMode = mode_;
      frame->croppingEnabled = FALSE;
      frame->cropOriginX = 0;
      frame->cropOriginY = 0;
      frame->stride = mode_.resolutionX * 2;
      raiseNewFrame(frame);
      getServices().releaseFrame(frame);
    }
  }

  std::shared_ptr<const TumSequence> seq_;
  OniVideoMode mode_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

class ReplayDevice final : public oni::driver::DeviceBase {
 public:
  explicit ReplayDevice(std::shared_ptr<const TumSequence> seq) : seq_(std::move(seq)), mode_(depth_mode(*seq_)) {
    sensor_.sensorType = ONI_SENSOR_DEPTH;
    sensor_.numSupportedVideoModes = 1;
    sensor_.pSupportedVideoModes = &mode_;
  }
  OniStatus getSensorInfoList(OniSensorInfo** sensors, int* count) override {
    *sensors = &sensor_;
    *count = 1;
    return ONI_STATUS_OK;
  }
  oni::driver::StreamBase* createStream(OniSensorType type) override {
    return type == ONI_SENSOR_DEPTH ? new ReplayStream(seq_) : nullptr;
  }
  void destroyStream(oni::driver::StreamBase* stream) override { delete stream; }

 private:
  std::shared_ptr<const TumSequence> seq_;
  OniVideoMode mode_;
  OniSensorInfo sensor_{};
};

class ReplayDriver final : public oni::driver::DriverBase {
 public:
  explicit ReplayDriver(OniDriverServices* services) : DriverBase(services) {}

  OniStatus initialize(oni::driver::DeviceConnectedCallback connected,
                       oni::driver::DeviceDisconnectedCallback disconnected,
                       oni::driver::DeviceStateChangedCallback changed, void* cookie) override {
    DriverBase::initialize(connected, disconnected, changed, cookie);
    if (const char* dir = std::getenv("GRASPFLOW_ONI_REPLAY")) announce(std::string(kScheme) + dir);
    return ONI_STATUS_OK;
  }
  OniStatus tryDevice(const char* uri) override {
    if (std::strncmp(uri, kScheme, std::strlen(kScheme)) != 0) return ONI_STATUS_ERROR;
    announce(uri);
    return ONI_STATUS_OK;
  }
  oni::driver::DeviceBase* deviceOpen(const char* uri, const char* /*mode*/) override {
    if (std::strncmp(uri, kScheme, std::strlen(kScheme)) != 0) return nullptr;
    try {
      auto seq = std::make_shared<TumSequence>(
          graspflow::sources::open_tum(uri + std::strlen(kScheme), graspflow::CameraIntrinsics{}, 5000.0));
      return new ReplayDevice(std::move(seq));
    } catch (const std::exception& e) {
      getServices().errorLoggerAppend("graspflow-replay: %s", e.what());
      return nullptr;
    }
  }
  void deviceClose(oni::driver::DeviceBase* device) override { delete device; }
  void shutdown() override {}

 private:
  void announce(const std::string& uri) {
    OniDeviceInfo info{};
    std::snprintf(info.uri, sizeof(info.uri), "%s", uri.c_str());
    std::snprintf(info.vendor, sizeof(info.vendor), "graspflow");
    std::snprintf(info.name, sizeof(info.name), "TUM recording replay");
    deviceConnected(&info);
  }
};

ReplayDriver* g_driver = nullptr;

}  // namespace

// The entry points OpenNI2 looks up in a driver library (OniDriverAPI.h's
// ONI_EXPORT_DRIVER list, written out: its macro needs OpenNI's XnLib).
using oni::driver::DeviceBase;
using oni::driver::StreamBase;

extern "C" {
ONI_C_API_EXPORT void oniDriverCreate(OniDriverServices* services) { g_driver = new ReplayDriver(services); }
ONI_C_API_EXPORT void oniDriverDestroy() {
  g_driver->shutdown();
  delete g_driver;
  g_driver = nullptr;
}
ONI_C_API_EXPORT OniStatus oniDriverInitialize(oni::driver::DeviceConnectedCallback connected,
                                               oni::driver::DeviceDisconnectedCallback disconnected,
                                               oni::driver::DeviceStateChangedCallback changed, void* cookie) {
  return g_driver->initialize(connected, disconnected, changed, cookie);
}
ONI_C_API_EXPORT OniStatus oniDriverTryDevice(const char* uri) { return g_driver->tryDevice(uri); }
ONI_C_API_EXPORT DeviceBase* oniDriverDeviceOpen(const char* uri, const char* mode) {
  return g_driver->deviceOpen(uri, mode);
}
ONI_C_API_EXPORT void oniDriverDeviceClose(DeviceBase* d) { g_driver->deviceClose(d); }
ONI_C_API_EXPORT OniStatus oniDriverDeviceGetSensorInfoList(DeviceBase* d, OniSensorInfo** s, int* n) {
  return d->getSensorInfoList(s, n);
}
ONI_C_API_EXPORT StreamBase* oniDriverDeviceCreateStream(DeviceBase* d, OniSensorType t) { return d->createStream(t); }
ONI_C_API_EXPORT void oniDriverDeviceDestroyStream(DeviceBase* d, StreamBase* s) { d->destroyStream(s); }
ONI_C_API_EXPORT OniStatus oniDriverDeviceSetProperty(DeviceBase* d, int id, const void* data, int size) {
  return d->setProperty(id, data, size);
}
ONI_C_API_EXPORT OniStatus oniDriverDeviceGetProperty(DeviceBase* d, int id, void* data, int* size) {
  return d->getProperty(id, data, size);
}
ONI_C_API_EXPORT OniBool oniDriverDeviceIsPropertySupported(DeviceBase* d, int id) { return d->isPropertySupported(id); }
ONI_C_API_EXPORT void oniDriverDeviceSetPropertyChangedCallback(DeviceBase* d, oni::driver::PropertyChangedCallback h,
                                                                void* cookie) {
  d->setPropertyChangedCallback(h, cookie);
}
ONI_C_API_EXPORT void oniDriverDeviceNotifyAllProperties(DeviceBase* d) { d->notifyAllProperties(); }
ONI_C_API_EXPORT OniStatus oniDriverDeviceInvoke(DeviceBase* d, int id, void* data, int size) {
  return d->invoke(id, data, size);
}
ONI_C_API_EXPORT OniBool oniDriverDeviceIsCommandSupported(DeviceBase* d, int id) { return d->isCommandSupported(id); }
ONI_C_API_EXPORT OniStatus oniDriverDeviceTryManualTrigger(DeviceBase* d) { return d->tryManualTrigger(); }
ONI_C_API_EXPORT OniBool oniDriverDeviceIsImageRegistrationModeSupported(DeviceBase* d, OniImageRegistrationMode m) {
  return d->isImageRegistrationModeSupported(m);
}
ONI_C_API_EXPORT void oniDriverStreamSetServices(StreamBase* s, OniStreamServices* services) {
  s->setServices(static_cast<oni::driver::StreamServices*>(services));
}
ONI_C_API_EXPORT OniStatus oniDriverStreamSetProperty(StreamBase* s, int id, const void* data, int size) {
  return s->setProperty(id, data, size);
}
ONI_C_API_EXPORT OniStatus oniDriverStreamGetProperty(StreamBase* s, int id, void* data, int* size) {
  return s->getProperty(id, data, size);
}
ONI_C_API_EXPORT OniBool oniDriverStreamIsPropertySupported(StreamBase* s, int id) { return s->isPropertySupported(id); }
ONI_C_API_EXPORT void oniDriverStreamSetPropertyChangedCallback(StreamBase* s, oni::driver::PropertyChangedCallback h,
                                                                void* cookie) {
  s->setPropertyChangedCallback(h, cookie);
}
ONI_C_API_EXPORT void oniDriverStreamNotifyAllProperties(StreamBase* s) { s->notifyAllProperties(); }
ONI_C_API_EXPORT OniStatus oniDriverStreamInvoke(StreamBase* s, int id, void* data, int size) {
  return s->invoke(id, data, size);
}
ONI_C_API_EXPORT OniBool oniDriverStreamIsCommandSupported(StreamBase* s, int id) { return s->isCommandSupported(id); }
ONI_C_API_EXPORT OniStatus oniDriverStreamStart(StreamBase* s) { return s->start(); }
ONI_C_API_EXPORT void oniDriverStreamStop(StreamBase* s) { s->stop(); }
ONI_C_API_EXPORT int oniDriverStreamGetRequiredFrameSize(StreamBase* s) { return s->getRequiredFrameSize(); }
ONI_C_API_EXPORT void oniDriverStreamSetNewFrameCallback(StreamBase* s, oni::driver::NewFrameCallback h, void* cookie) {
  s->setNewFrameCallback(h, cookie);
}
ONI_C_API_EXPORT OniStatus oniDriverStreamConvertDepthToColorCoordinates(StreamBase* s, StreamBase* color, int x, int y,
                                                                        OniDepthPixel z, int* cx, int* cy) {
  return s->convertDepthToColorCoordinates(color, x, y, z, cx, cy);
}
ONI_C_API_EXPORT void* oniDriverEnableFrameSync(StreamBase** streams, int count) {
  return g_driver->enableFrameSync(streams, count);
}
ONI_C_API_EXPORT void oniDriverDisableFrameSync(void* group) { g_driver->disableFrameSync(group); }
}
