// Python bindings: load a graph, feed it depth frames (numpy uint16 or
// float32) and IMU samples, and receive each frame's result as a dict (the
// result stream's record, docs/formats.md §2), in frame order.
//
//   import graspflow
//   with graspflow.Pipeline("graphs/paper.yaml") as p:
//       r = p.process(depth, fx=525, fy=525, cx=319.5, cy=239.5, accel=(0, -9.8, 0))
//       print(r["mode"], [o["grasp"] for o in r["objects"]])
//
// The graph runs on its own threads: its source is replaced by an
// external_source fed from here, its file-writing sinks are left out (a
// Pipeline writes nothing unless a sink is given a path with `set`).
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <atomic>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "builtin/builtin.h"
#include "builtin/external_source.h"
#include "builtin/result_sinks.h"
#include "graspflow/graph.h"
#include "io/camera_model.h"

namespace py = pybind11;

namespace graspflow::python {
namespace {

std::atomic<int> g_next_channel{0};

class Pipeline {
 public:
  Pipeline(const std::string& graph, const std::vector<std::string>& set, const std::string& plane,
           const std::string& objects, int threads)
      : plane_ref_(plane), objects_ref_(objects) {
    nodes::builtin_library();
    channel_name_ = "python-" + std::to_string(g_next_channel++);
    channel_ = sources::FrameChannel::open(channel_name_);
    LoadOptions load;
    for (const auto& s : set) load.overrides.push_back(Override::parse(s));
    load.source_type = "external_source";
    load.source_params_yaml = "{channel: '" + channel_name_ + "'}";
    load.without_file_sinks = true;
    try {
      graph_.emplace(Graph::load(graph, load));
    } catch (...) {
      sources::FrameChannel::release(channel_name_);
      throw;
    }
    sources::FrameChannel::release(channel_name_);
    RunOptions run;
    if (threads > 0) {
      ExecutionSettings e = graph_->execution();
      e.threads = threads;
      run.execution = e;
    }
    run.on_frame_values = [this](const FrameRecord& r, const FrameValues& v) {
      const PlaneEstimate* p = plane_ref_.empty() ? nullptr : v.get<PlaneEstimate>(plane_ref_);
      const Objects* o = objects_ref_.empty() ? nullptr : v.get<Objects>(objects_ref_);
      std::string line = sinks::format_result_line(r, nullptr, p, o);
      std::lock_guard lock(mutex_);
      results_.push_back(std::move(line));
      ++delivered_;
      changed_.notify_all();
    };
    runner_ = std::thread([this, run] {
      try {
        graph_->run(run);
      } catch (const std::exception& e) {
        std::lock_guard lock(mutex_);
        error_ = e.what();
      }
      std::lock_guard lock(mutex_);
      finished_ = true;
      changed_.notify_all();
    });
  }
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;
  ~Pipeline() {
    channel_->close();
    if (runner_.joinable()) runner_.join();
  }

  /// Queues one frame; its result comes with results() or close().
  void push(const py::array& depth, double fx, double fy, std::optional<double> cx, std::optional<double> cy,
            double depth_scale, std::optional<std::vector<double>> accel, std::optional<std::vector<double>> gyro,
            std::optional<double> stamp, std::optional<std::vector<double>> imu_to_camera,
            std::optional<std::vector<double>> depth_noise, double max_range) {
    if (channel_->closed()) throw std::runtime_error("the pipeline is closed");
    DepthFrame f = to_frame(depth, fx, fy, cx, cy, depth_scale, depth_noise, max_range);
    std::optional<ImuSample> imu;
    const double t = stamp ? *stamp : 0.1 * static_cast<double>(pushed_);
    if (accel) {
      ImuSample s;
      s.stamp = t;
      s.accel = vec3(*accel, "accel");
      if (gyro) s.gyro = vec3(*gyro, "gyro"), s.has_gyro = true;
      if (imu_to_camera) {
        const std::string problem = sources::imu_to_camera_problem(*imu_to_camera);
        if (!problem.empty()) throw std::invalid_argument("imu_to_camera: " + problem);
        std::copy(imu_to_camera->begin(), imu_to_camera->end(), s.imu_to_camera.begin());
      }
      imu = s;
    } else if (gyro) {
      throw std::invalid_argument("gyro without accel: give the accelerometer too");
    }
    {
      py::gil_scoped_release release;
      channel_->push(std::move(f), std::move(imu), t);
    }
    ++pushed_;
  }

  /// One frame in, its result out (waits for it).
  py::object process(const py::array& depth, double fx, double fy, std::optional<double> cx,
                     std::optional<double> cy, double depth_scale, std::optional<std::vector<double>> accel,
                     std::optional<std::vector<double>> gyro, std::optional<double> stamp,
                     std::optional<std::vector<double>> imu_to_camera,
                     std::optional<std::vector<double>> depth_noise, double max_range) {
    push(depth, fx, fy, cx, cy, depth_scale, accel, gyro, stamp, imu_to_camera, depth_noise, max_range);
    std::string line;
    {
      py::gil_scoped_release release;
      std::unique_lock lock(mutex_);
      changed_.wait(lock, [&] { return delivered_ >= pushed_ || finished_; });
      if (delivered_ < pushed_) throw std::runtime_error("the graph stopped: " + error_);
      // Results come in frame order, so this frame's is the newest; earlier
      // pushes' results stay queued for results().
      line = std::move(results_.back());
      results_.pop_back();
    }
    return parse(line);
  }

  /// The results ready so far, in frame order.
  py::list results() {
    py::list out;
    std::deque<std::string> ready;
    {
      std::lock_guard lock(mutex_);
      ready.swap(results_);
    }
    for (const auto& l : ready) out.append(parse(l));
    return out;
  }

  /// Ends the stream, waits for the graph, returns the results not yet taken.
  py::list close() {
    channel_->close();
    {
      py::gil_scoped_release release;
      if (runner_.joinable()) runner_.join();
    }
    if (!error_.empty()) throw std::runtime_error("the graph failed: " + error_);
    return results();
  }

  std::vector<std::string> modes() const { return graph_->modes(); }

 private:
  static Vec3 vec3(const std::vector<double>& v, const char* what) {
    if (v.size() != 3) throw std::invalid_argument(std::string(what) + ": 3 numbers");
    return {v[0], v[1], v[2]};
  }
  static py::object parse(const std::string& line) {
    return py::module_::import("json").attr("loads")(line);
  }
  static DepthFrame to_frame(const py::array& depth, double fx, double fy, std::optional<double> cx,
                             std::optional<double> cy, double depth_scale,
                             const std::optional<std::vector<double>>& noise, double max_range) {
    if (depth.ndim() != 2) throw std::invalid_argument("depth: a 2-D array (rows, columns)");
    if (!(fx > 0 && fy > 0)) throw std::invalid_argument("fx, fy: focal lengths in pixels, > 0");
    const auto h = static_cast<int>(depth.shape(0)), w = static_cast<int>(depth.shape(1));
    if (w < 2 || h < 2) throw std::invalid_argument("depth: at least 2 x 2 pixels");
    DepthFrame f;
    f.origin = "python";
    f.camera.width = w;
    f.camera.height = h;
    f.camera.fx = fx;
    f.camera.fy = fy;
    f.camera.cx = cx ? *cx : 0.5 * (w - 1);
    f.camera.cy = cy ? *cy : 0.5 * (h - 1);
    f.camera.max_range = max_range;
    if (noise) {
      if (noise->size() != 3 || (*noise)[0] < 0 || (*noise)[1] < 0 || (*noise)[2] < 0)
        throw std::invalid_argument("depth_noise: (sigma0, sigma1, sigma2), each >= 0 (sigma(z) = s0 + s1 z + s2 z^2, m)");
      f.camera.noise = {(*noise)[0], (*noise)[1], (*noise)[2]};
    }
    f.depth.resize(static_cast<std::size_t>(w) * h);
    if (py::isinstance<py::array_t<std::uint16_t>>(depth)) {
      if (!(depth_scale > 0)) throw std::invalid_argument("depth_scale: units per metre, > 0");
      const auto a = py::array_t<std::uint16_t, py::array::c_style | py::array::forcecast>::ensure(depth);
      const std::uint16_t* d = a.data();
      for (std::size_t i = 0; i < f.depth.size(); ++i) f.depth[i] = static_cast<float>(d[i] / depth_scale);
    } else if (py::isinstance<py::array_t<float>>(depth) || py::isinstance<py::array_t<double>>(depth)) {
      const auto a = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(depth);
      const float* d = a.data();
      for (std::size_t i = 0; i < f.depth.size(); ++i)
        f.depth[i] = std::isfinite(d[i]) && d[i] > 0 ? d[i] : 0.0f;  // NaN, inf, <= 0: no depth
    } else {
      throw std::invalid_argument("depth: dtype uint16 (with depth_scale) or float32 metres");
    }
    return f;
  }

  std::string plane_ref_, objects_ref_;
  std::string channel_name_;
  std::shared_ptr<sources::FrameChannel> channel_;
  std::optional<Graph> graph_;
  std::thread runner_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<std::string> results_;  ///< not yet returned, in frame order
  std::size_t pushed_ = 0, delivered_ = 0;
  bool finished_ = false;
  std::string error_;
};

}  // namespace
}  // namespace graspflow::python

// The keyword arguments of one frame, shared by Pipeline.process and .push.
#define FRAME_ARGS                                                                                          \
  py::arg("depth"), py::kw_only(), py::arg("fx"), py::arg("fy"), py::arg("cx") = py::none(),                \
      py::arg("cy") = py::none(), py::arg("depth_scale") = 1000.0, py::arg("accel") = py::none(),           \
      py::arg("gyro") = py::none(), py::arg("stamp") = py::none(), py::arg("imu_to_camera") = py::none(),   \
      py::arg("depth_noise") = py::none(), py::arg("max_range") = 10.0

PYBIND11_MODULE(graspflow, m) {
  using graspflow::python::Pipeline;
  m.doc() = "graspflow: context-gated perception graphs (load a graph, feed depth + IMU, get results)";
  py::class_<Pipeline>(m, "Pipeline")
      .def(py::init<const std::string&, const std::vector<std::string>&, const std::string&, const std::string&,
                    int>(),
           py::arg("graph"), py::arg("set") = std::vector<std::string>{}, py::arg("plane") = "plane/plane",
           py::arg("objects") = "gate/objects", py::arg("threads") = 0,
           "Loads a graph file (its source replaced by frames from Python, its file sinks left out); "
           "`set`: overrides as NODE.PARAM=VALUE; `plane`, `objects`: the NODE/PORT the results read.")
      .def("process", &Pipeline::process, FRAME_ARGS,
           "One frame in (depth: uint16 with depth_scale per metre, or float32 metres; 0/NaN = no depth), "
           "its result out as a dict. accel: specific force in the IMU frame (m/s^2).")
      .def("push", &Pipeline::push, FRAME_ARGS,
           "Queues a frame without waiting; results() / close() return its result in frame order.")
      .def("results", &Pipeline::results, "The results ready so far, in frame order.")
      .def("close", &Pipeline::close, "Ends the stream, waits for the graph, returns the remaining results.")
      .def_property_readonly("modes", &Pipeline::modes)
      .def("__enter__", [](Pipeline& p) -> Pipeline& { return p; }, py::return_value_policy::reference)
      .def("__exit__", [](Pipeline& p, py::object, py::object, py::object) { p.close(); });
}
