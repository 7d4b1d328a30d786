#include "eval_command.h"

#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "eval/evaluation.h"
#include "eval/suite.h"
#include "graspflow/graph.h"
#include "graspflow/output_file.h"
#include "io/data_path.h"
#include "write_file.h"

namespace graspflow::apps {
namespace fs = std::filesystem;

namespace {

// "crowded kitchen" -> "crowded_kitchen": a folder name.
std::string slug(const std::string& name) {
  std::string out;
  for (char c : name) out += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return out;
}

// One status line per sequence, redrawn in place on a terminal.
class Progress {
 public:
  explicit Progress(std::string name) : name_(std::move(name)), tty_(isatty(STDERR_FILENO) != 0) {}
  void frame(const FrameRecord& f) {
    ++frames_;
    if (tty_ && frames_ % 10 == 0) {
      std::fprintf(stderr, "\r  %-28s frame %6llu  %7.1f frames/s", name_.c_str(),
                   static_cast<unsigned long long>(f.frame), rate());
      std::fflush(stderr);
    }
  }
  void done() {
    std::fprintf(stderr, "%s  %-28s %6llu frames  %7.1f frames/s\n", tty_ ? "\r" : "", name_.c_str(),
                 static_cast<unsigned long long>(frames_), rate());
  }

 private:
  double rate() const {
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    return s > 0 ? static_cast<double>(frames_) / s : 0.0;
  }
  std::string name_;
  bool tty_;
  std::uint64_t frames_ = 0;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

}  // namespace

int cmd_eval(const EvalArgs& a) {
  struct Job {
    eval::SequenceRun run;
    eval::SuiteSequence seq;  // recording recipe (suite only)
    bool record = false;
  };
  std::vector<Job> jobs;
  std::string suite_name = "eval";
  eval::Suite suite;
  // Recorded suite sequences go to --work, or to a temporary folder that is
  // removed when the command ends (never into the working directory).
  struct TempWork {
    fs::path dir;
    ~TempWork() {
      std::error_code ec;
      if (!dir.empty()) fs::remove_all(dir, ec);
    }
  } temp_work;
  std::string work_dir = a.work_dir;
  try {
    for (const auto& p : a.plugins) load_plugin(p);
    if (a.suite.empty() == a.inputs.empty())
      throw std::invalid_argument("give either --suite SUITE.yaml or one or more --input SEQ");
    std::string graph = a.graph;
    if (!a.suite.empty()) {
      suite = eval::load_suite(a.suite);
      suite_name = suite.name;
      if (work_dir.empty()) {
        temp_work.dir = fs::temp_directory_path() / ("graspflow-eval-" + std::to_string(::getpid()));
        work_dir = temp_work.dir.string();
      }
      if (graph.empty()) graph = suite.graph;
      for (const auto& q : suite.sequences) {
        Job j;
        j.seq = q;
        j.record = q.input.empty();
        j.run.name = q.name;
        j.run.input = j.record ? (fs::path(work_dir) / slug(suite.name) / slug(q.name)).string() : q.input;
        j.run.sets = q.sets;
        jobs.push_back(std::move(j));
      }
    } else {
      if (graph.empty()) throw std::invalid_argument("eval needs a GRAPH with --input");
      for (const auto& in : a.inputs) {
        if (!fs::exists(fs::path(in) / "groundtruth.jsonl"))
          throw std::invalid_argument("--input " + in + ": no groundtruth.jsonl (record one with `graspflow record`)");
        Job j;
        j.run.name = fs::path(in).filename().string();
        j.run.input = in;
        jobs.push_back(std::move(j));
      }
    }
    for (auto& j : jobs) {
      j.run.graph = graph;
      j.run.sets.insert(j.run.sets.end(), a.sets.begin(), a.sets.end());
      j.run.objects_ref = a.objects_ref;
      j.run.truth_ref = a.truth_ref;
      j.run.options.match_radius = a.match_radius;
      j.run.options.object_range = a.object_range;
      for (const auto& s : j.run.sets) Override::parse(s);  // bad --set: usage error now
    }
    // A report that could never be written: said before the sequences run.
    if (!a.report_dir.empty()) {
      try {
        check_folder_creatable(a.report_dir);
      } catch (const std::exception& e) {
        throw std::invalid_argument("--report: " + std::string(e.what()));
      }
    }
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  }

  std::vector<eval::EvalReport> reports;
  eval::EvalReport total;
  total.name = suite_name + " (all)";
  std::vector<std::string> failures;
  for (auto& j : jobs) {
    try {
      if (j.record) {
        fs::remove_all(j.run.input);
        eval::record(j.seq, j.run.input);
      }
      Progress progress(j.run.name);
      j.run.on_frame = [&](const FrameRecord& f) { progress.frame(f); };
      eval::EvalReport r = eval::evaluate_sequence(j.run);
      r.paper = j.seq.paper;
      progress.done();
      std::cout << eval::summary(r);
      for (const auto& f : eval::check(r, j.seq.expect)) failures.push_back(f);
      total.merge(r);
      reports.push_back(std::move(r));
    } catch (const GraphError& e) {
      for (const auto& d : e.diagnostics()) std::cerr << "error: " << d.format() << "\n";
      return 2;
    } catch (const std::exception& e) {
      std::cerr << "error: " << j.run.name << ": " << e.what() << "\n";
      return 1;
    }
  }
  std::cout << eval::summary(total);
  eval::EvalOptions options;
  options.match_radius = a.match_radius;
  options.object_range = a.object_range;
  if (!a.report_dir.empty()) {
    std::error_code ec;
    fs::create_directories(a.report_dir, ec);
    std::string md = "## Evaluation: " + suite_name + "\n\n" + eval::to_markdown(reports, total, options);
    std::string figures;
    for (const auto& [file, svg] : eval::render_plots(suite, reports, options, &figures))
      if (!write_file((fs::path(a.report_dir) / file).string(), svg)) return 1;
    if (!figures.empty()) md += "\n### Figures\n\n" + figures;
    if (!suite.noise.camera.empty()) {
      const eval::NoiseReport noise = eval::run_noise(suite.noise, 1);
      for (const auto& [file, svg] : noise.plots)
        if (!write_file((fs::path(a.report_dir) / file).string(), svg)) return 1;
      if (!write_file((fs::path(a.report_dir) / "noise.json").string(), noise.json)) return 1;
      md += "\n### Planar noise (the camera model, through the simulator and ransac_plane)\n\n" + noise.markdown;
    }
    if (!write_file((fs::path(a.report_dir) / "report.json").string(), eval::to_json(reports, total, options)) ||
        !write_file((fs::path(a.report_dir) / "report.md").string(), md))
      return 1;
    std::cout << "report: " << (fs::path(a.report_dir) / "report.md").string() << "\n";
  }
  for (const auto& f : failures) std::cerr << "expectation not met: " << f << "\n";
  return a.check && !failures.empty() ? 1 : 0;
}

}  // namespace graspflow::apps
