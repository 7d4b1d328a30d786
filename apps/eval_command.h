// `graspflow eval`: a graph over sequences with ground truth, or a suite.
#pragma once

#include <string>
#include <vector>

namespace graspflow::apps {

struct EvalArgs {
  std::string graph;
  std::vector<std::string> inputs;
  std::string suite;
  std::string report_dir;
  std::string work_dir;  ///< "" = a temporary folder, removed afterwards
  std::vector<std::string> sets;
  std::string objects_ref = "gate/objects";
  std::string truth_ref = "source/truth";
  double match_radius = 0.05;
  double object_range = 1.0;
  bool check = false;
  std::vector<std::string> plugins;
};

/// Exit code: 0 ok, 2 bad usage / invalid graph or suite, 1 runtime failure
/// or (with --check) an expectation not met.
int cmd_eval(const EvalArgs& args);

}  // namespace graspflow::apps
