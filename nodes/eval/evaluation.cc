#include "evaluation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

namespace graspflow::eval {
double dist(const Vec3& a, const Vec3& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                   (a[2] - b[2]) * (a[2] - b[2]));
}

double grasp_error(const std::array<Vec3, 2>& est, const std::array<Vec3, 2>& gt) {
  return std::min(std::max(dist(est[0], gt[0]), dist(est[1], gt[1])),
                  std::max(dist(est[0], gt[1]), dist(est[1], gt[0])));
}

namespace {

std::string fmt(double v, int digits = 1) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string pct(double v) { return v < 0 ? "–" : fmt(100 * v, 1) + " %"; }

/// A candidate pairing of a (truth object or thing) with b (estimate), d apart.
struct Pair {
  double d;
  std::size_t a, b;
};

/// One to one, nearest pairs first: calls keep(a, b) for each pair kept,
/// skipping those whose a or b is already taken (a b with used[b] set too).
template <class Keep>
void nearest_first(std::vector<Pair> pairs, std::size_t na, std::vector<bool> used, Keep&& keep) {
  std::stable_sort(pairs.begin(), pairs.end(), [](const Pair& x, const Pair& y) { return x.d < y.d; });
  std::vector<bool> taken(na, false);
  for (const Pair& p : pairs) {
    if (taken[p.a] || used[p.b]) continue;
    taken[p.a] = used[p.b] = true;
    keep(p.a, p.b);
  }
}

}  // namespace

Stats Stats::of(std::vector<double> v) {
  Stats s;
  s.n = v.size();
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  auto q = [&](double f) {  // linear interpolation between order statistics
    const double pos = f * static_cast<double>(v.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
  };
  s.median = q(0.5);
  s.p95 = q(0.95);
  s.max = v.back();
  return s;
}

double EvalReport::accuracy(const std::string& mode) const {
  const auto it = confusion.find(mode);
  if (it == confusion.end()) return -1;
  std::size_t all = 0, right = 0;
  for (const auto& [est, n] : it->second) {
    all += n;
    if (est == mode) right += n;
  }
  return all == 0 ? -1 : static_cast<double>(right) / static_cast<double>(all);
}

double EvalReport::overall_accuracy() const {
  std::size_t all = 0, right = 0;
  for (const auto& [truth, row] : confusion)
    for (const auto& [est, n] : row) {
      all += n;
      if (est == truth) right += n;
    }
  return all == 0 ? -1 : static_cast<double>(right) / static_cast<double>(all);
}

void Evaluator::count_on_others(const GroundTruth& truth, const Objects& objects, const std::vector<bool>& used) {
  // Each ungraded thing takes at most one detection (a second fragment of it
  // is false), the one nearest its centre.
  std::vector<Pair> pairs;
  for (std::size_t t = 0; t < truth.others.size(); ++t) {
    const GroundTruthOther& g = truth.others[t];
    for (std::size_t e = 0; e < objects.objects.size(); ++e) {
      if (used[e]) continue;
      const Vec3& c = objects.objects[e].centroid;
      const Vec3 rel{c[0] - g.center[0], c[1] - g.center[1], c[2] - g.center[2]};
      bool inside = true;
      for (int a = 0; a < 3 && inside; ++a) {
        const double along = rel[0] * g.axes[a][0] + rel[1] * g.axes[a][1] + rel[2] * g.axes[a][2];
        inside = std::abs(along) <= g.half[a] + options_.other_margin;
      }
      if (inside) pairs.push_back({dist(c, g.center), t, e});
    }
  }
  nearest_first(std::move(pairs), truth.others.size(), used, [&](std::size_t, std::size_t) { ++report_.on_others; });
}

double EvalReport::raw_accuracy() const {
  std::size_t all = 0;
  for (const auto& [truth, row] : confusion)
    for (const auto& [est, n] : row) all += n;
  return all == 0 ? -1 : static_cast<double>(raw_right) / static_cast<double>(all);
}

double EvalReport::recall() const {
  return truth_objects == 0 ? -1 : static_cast<double>(found_objects) / static_cast<double>(truth_objects);
}

double EvalReport::intent() const {
  return intent_frames == 0 ? -1 : static_cast<double>(intent_right) / static_cast<double>(intent_frames);
}

double EvalReport::precision() const {
  return detections == 0 ? -1 : static_cast<double>(true_detections()) / static_cast<double>(detections);
}

void EvalReport::merge(const EvalReport& o) {
  frames += o.frames;
  for (const auto& [t, row] : o.confusion)
    for (const auto& [e, n] : row) confusion[t][e] += n;
  for (const auto& [k, n] : o.outcomes) outcomes[k] += n;
  truth_objects += o.truth_objects;
  found_objects += o.found_objects;
  detections += o.detections;
  on_others += o.on_others;
  truth_beyond_range += o.truth_beyond_range;
  detections_beyond_range += o.detections_beyond_range;
  intent_frames += o.intent_frames;
  intent_right += o.intent_right;
  auto append = [](std::vector<double>& a, const std::vector<double>& b) { a.insert(a.end(), b.begin(), b.end()); };
  append(grasp_error_mm, o.grasp_error_mm);
  append(width_error_mm, o.width_error_mm);
  append(distance_m, o.distance_m);
  append(grasp_jitter_mm, o.grasp_jitter_mm);
  append(delay_frames, o.delay_frames);
  append(delay_ms, o.delay_ms);
  append(latency_ms, o.latency_ms);
  append(support_hidden, o.support_hidden);
  never_decided += o.never_decided;
  switches += o.switches;
  spurious_switches += o.spurious_switches;
  raw_switches += o.raw_switches;
  raw_spurious_switches += o.raw_spurious_switches;
  raw_right += o.raw_right;
}

Evaluator::Evaluator(std::string name, EvalOptions options) : options_(options) {
  report_.name = std::move(name);
}

void Evaluator::add(const FrameRecord& f, const Objects* objects,
                    const GroundTruth* truth) {
  ++report_.frames;
  ++report_.outcomes[to_string(f.outcome)];
  report_.latency_ms.push_back(f.latency_ms);
  if (truth == nullptr) return;
  // Objects beyond the graded range count neither way (the target's index
  // follows its object).
  const auto beyond = [&](const Vec3& c) {
    return options_.object_range > 0 && dist(c, Vec3{0, 0, 0}) > options_.object_range;
  };
  GroundTruth graded_truth;
  if (std::any_of(truth->objects.begin(), truth->objects.end(), [&](const auto& g) { return beyond(g.centroid); })) {
    graded_truth = *truth;
    report_.truth_beyond_range += std::erase_if(graded_truth.objects, [&](const auto& g) { return beyond(g.centroid); });
    truth = &graded_truth;
  }
  Objects graded_objects;
  if (objects != nullptr &&
      std::any_of(objects->objects.begin(), objects->objects.end(), [&](const auto& e) { return beyond(e.centroid); })) {
    graded_objects.target_confidence = objects->target_confidence;
    for (std::size_t e = 0; e < objects->objects.size(); ++e) {
      if (beyond(objects->objects[e].centroid)) {
        ++report_.detections_beyond_range;
        continue;
      }
      if (static_cast<int>(e) == objects->target) graded_objects.target = static_cast<int>(graded_objects.objects.size());
      graded_objects.objects.push_back(objects->objects[e]);
    }
    objects = &graded_objects;
  }
  report_.confusion[truth->mode][f.mode] += 1;
  if (f.raw_mode == truth->mode) ++report_.raw_right;
  // Switches: a change of the decision; spurious when it goes anywhere but
  // the true mode (a switch back to the truth ends a flicker, it is not one).
  auto count_switch = [&](std::string& last, const std::string& now, std::size_t& all,
                          std::size_t& spurious) {
    if (now == last) return;
    ++all;
    if (now != truth->mode) ++spurious;
    last = now;
  };
  count_switch(last_mode_, f.mode, report_.switches, report_.spurious_switches);
  count_switch(last_raw_, f.raw_mode, report_.raw_switches, report_.raw_spurious_switches);
  if (truth->support_hidden >= 0) report_.support_hidden.push_back(truth->support_hidden);
  // Decision delay: from a change of the true mode (the first frame counts as
  // one) to the first frame with the right estimate.
  if (truth->mode != last_truth_) {
    if (waiting_) ++report_.never_decided;
    last_truth_ = truth->mode;
    waiting_ = true;
    change_frame_ = f.frame;
    change_stamp_ = f.stamp;
  }
  if (waiting_ && f.mode == truth->mode) {
    report_.delay_frames.push_back(static_cast<double>(f.frame - change_frame_));
    report_.delay_ms.push_back(1000.0 * (f.stamp - change_stamp_));
    waiting_ = false;
  }
  // Objects: true objects and estimates matched one to one, nearest pairs
  // first, within the match radius. Unmatched true objects lower the recall,
  // unmatched estimates the precision.
  report_.truth_objects += truth->objects.size();
  // Intent: the true target, when named and within range.
  std::optional<std::size_t> target;
  if (!truth->target.empty())
    for (std::size_t t = 0; t < truth->objects.size(); ++t)
      if (truth->objects[t].name == truth->target &&
          dist(truth->objects[t].centroid, Vec3{0, 0, 0}) <= options_.intent_range)
        target = t;
  if (target) ++report_.intent_frames;
  if (objects == nullptr) return;
  report_.detections += objects->objects.size();
  std::vector<Pair> pairs;
  for (std::size_t t = 0; t < truth->objects.size(); ++t)
    for (std::size_t e = 0; e < objects->objects.size(); ++e)
      if (const double d = dist(objects->objects[e].centroid, truth->objects[t].centroid); d <= options_.match_radius)
        pairs.push_back({d, t, e});
  std::vector<const DetectedObject*> match(truth->objects.size(), nullptr);
  std::vector<bool> used(objects->objects.size(), false);
  nearest_first(std::move(pairs), truth->objects.size(), std::vector<bool>(objects->objects.size(), false),
                [&](std::size_t t, std::size_t e) {
                  match[t] = &objects->objects[e];
                  used[e] = true;
                });
  count_on_others(*truth, *objects, used);
  if (target && objects->target >= 0 && static_cast<std::size_t>(objects->target) < objects->objects.size() &&
      match[*target] == &objects->objects[static_cast<std::size_t>(objects->target)])
    ++report_.intent_right;
  for (std::size_t t = 0; t < truth->objects.size(); ++t) {
    const DetectedObject* best = match[t];
    if (best == nullptr) continue;
    const GroundTruthObject& g = truth->objects[t];
    ++report_.found_objects;
    report_.grasp_error_mm.push_back(1000.0 * grasp_error(best->grasp, g.grasp));
    report_.width_error_mm.push_back(
        1000.0 * std::abs(dist(best->grasp[0], best->grasp[1]) - dist(g.grasp[0], g.grasp[1])));
    report_.distance_m.push_back(dist(g.centroid, Vec3{0, 0, 0}));
    // The pairing grasp_error chose, as error vectors.
    const bool swapped = std::max(dist(best->grasp[0], g.grasp[1]), dist(best->grasp[1], g.grasp[0])) <
                         std::max(dist(best->grasp[0], g.grasp[0]), dist(best->grasp[1], g.grasp[1]));
    std::array<Vec3, 2> error{};
    for (int k = 0; k < 2; ++k) {
      const Vec3& e = best->grasp[swapped ? 1 - k : k];
      for (int a = 0; a < 3; ++a) error[k][a] = e[a] - g.grasp[k][a];
    }
    const std::string key = g.name.empty() ? "#" + std::to_string(t) : g.name;
    const auto last = last_error_.find(key);
    if (last != last_error_.end() && last->second.frame + 1 == f.frame) {
      for (int k = 0; k < 2; ++k) {
        const Vec3& a = error[k];
        const Vec3& b = last->second.error[k];
        report_.grasp_jitter_mm.push_back(1000.0 * dist(a, b) / std::sqrt(2.0));
      }
    }
    last_error_[key] = {f.frame, error};
  }
}

EvalReport Evaluator::finish() {
  if (waiting_) ++report_.never_decided;
  waiting_ = false;
  return report_;
}

std::vector<DistanceBin> by_distance(const EvalReport& r, double width) {
  std::map<long, DistanceBin> bins;
  for (std::size_t i = 0; i < r.distance_m.size(); ++i) {
    const long k = static_cast<long>(std::floor(r.distance_m[i] / width));
    bins[k].lo = static_cast<double>(k) * width;
    bins[k].errors.push_back(r.grasp_error_mm[i]);
  }
  std::vector<DistanceBin> out;
  for (auto& [k, b] : bins) out.push_back(std::move(b));
  return out;
}

namespace {

nlohmann::ordered_json stats_json(const std::vector<double>& v) {
  const Stats s = Stats::of(v);
  return {{"n", s.n}, {"median", s.median}, {"p95", s.p95}, {"max", s.max}};
}

nlohmann::ordered_json report_json(const EvalReport& r, const EvalOptions& o) {
  nlohmann::ordered_json j;
  j["name"] = r.name;
  if (!r.paper.empty()) j["paper"] = r.paper;
  j["frames"] = r.frames;
  j["outcomes"] = r.outcomes;
  j["confusion"] = r.confusion;
  nlohmann::ordered_json acc = nlohmann::ordered_json::object();
  for (const auto& [mode, row] : r.confusion) acc[mode] = r.accuracy(mode);
  j["accuracy"] = acc;
  j["overall_accuracy"] = r.overall_accuracy();
  j["objects"] = {{"truth", r.truth_objects},         {"found", r.found_objects},
                  {"recall", r.recall()},               {"detections", r.detections},
                  {"on_ungraded", r.on_others},        {"true_detections", r.true_detections()},
                  {"precision", r.precision()},         {"truth_beyond_range", r.truth_beyond_range},
                  {"detections_beyond_range", r.detections_beyond_range}};
  if (r.intent_frames > 0)
    j["intent"] = {{"frames", r.intent_frames}, {"right", r.intent_right}, {"accuracy", r.intent()}};
  j["grasp_error_mm"] = stats_json(r.grasp_error_mm);
  j["width_error_mm"] = stats_json(r.width_error_mm);
  j["grasp_jitter_mm"] = stats_json(r.grasp_jitter_mm);
  nlohmann::ordered_json bins = nlohmann::ordered_json::array();
  for (const auto& b : by_distance(r, o.distance_bin)) {
    auto s = stats_json(b.errors);
    s["from_m"] = b.lo;
    s["to_m"] = b.lo + o.distance_bin;
    bins.push_back(s);
  }
  j["grasp_error_by_distance"] = bins;
  j["decision_delay_frames"] = stats_json(r.delay_frames);
  j["decision_delay_ms"] = stats_json(r.delay_ms);
  j["never_decided"] = r.never_decided;
  j["switches"] = {{"all", r.switches},
                   {"spurious", r.spurious_switches},
                   {"raw_all", r.raw_switches},
                   {"raw_spurious", r.raw_spurious_switches}};
  j["raw_overall_accuracy"] = r.raw_accuracy();
  j["latency_ms"] = stats_json(r.latency_ms);
  if (!r.support_hidden.empty()) j["support_hidden"] = stats_json(r.support_hidden);
  return j;
}

}  // namespace

std::string to_json(const std::vector<EvalReport>& sequences, const EvalReport& total,
                    const EvalOptions& options) {
  nlohmann::ordered_json j;
  j["match_radius_m"] = options.match_radius;
  j["other_margin_m"] = options.other_margin;
  j["intent_range_m"] = options.intent_range;
  j["object_range_m"] = options.object_range;
  j["total"] = report_json(total, options);
  j["sequences"] = nlohmann::ordered_json::array();
  for (const auto& s : sequences) j["sequences"].push_back(report_json(s, options));
  return j.dump(2) + "\n";
}

std::string to_markdown(const std::vector<EvalReport>& sequences, const EvalReport& total,
                        const EvalOptions& options) {
  std::ostringstream md;
  md << "### Per sequence\n\n"
     << "| sequence | frames | true mode | accuracy | recall | precision | grasp error median / p95 (mm) | "
        "width error median / p95 (mm) | grasp jitter median (mm) | decision delay (frames) | spurious switches (raw) | table hidden (median) | paper |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& s : sequences) {
    std::string modes;
    for (const auto& [m, row] : s.confusion) modes += (modes.empty() ? "" : ", ") + m;
    const Stats g = Stats::of(s.grasp_error_mm), w = Stats::of(s.width_error_mm);
    const Stats d = Stats::of(s.delay_frames);
    md << "| " << s.name << " | " << s.frames << " | " << modes << " | " << pct(s.overall_accuracy())
       << " | " << pct(s.recall()) << " | " << pct(s.precision()) << " | "
       << (g.n ? fmt(g.median) + " / " + fmt(g.p95) : "–") << " | "
       << (w.n ? fmt(w.median) + " / " + fmt(w.p95) : "–") << " | "
       << (s.grasp_jitter_mm.empty() ? "–" : fmt(Stats::of(s.grasp_jitter_mm).median)) << " | "
       << (d.n ? fmt(d.max, 0) : "–") << (s.never_decided ? " (never: " + std::to_string(s.never_decided) + ")" : "")
       << " | " << s.spurious_switches << " (" << s.raw_spurious_switches << ")"
       << " | " << (s.support_hidden.empty() ? "–" : pct(Stats::of(s.support_hidden).median))
       << " | " << (s.paper.empty() ? "–" : s.paper) << " |\n";
  }
  // Confusion matrix over every mode seen, true in rows.
  std::set<std::string> cols;
  for (const auto& [t, row] : total.confusion)
    for (const auto& [e, n] : row) cols.insert(e), cols.insert(t);
  md << "\n### Mode confusion (all sequences; rows: true mode, columns: estimated)\n\n| true \\ estimated |";
  for (const auto& c : cols) md << " " << c << " |";
  md << " accuracy |\n|---|";
  for (std::size_t i = 0; i <= cols.size(); ++i) md << "---|";
  md << "\n";
  for (const auto& [t, row] : total.confusion) {
    md << "| " << t << " |";
    for (const auto& c : cols) {
      const auto it = row.find(c);
      md << " " << (it == row.end() ? 0 : it->second) << " |";
    }
    md << " " << pct(total.accuracy(t)) << " |\n";
  }
  md << "\n### Grasp error against distance (objects found, per sequence)\n\n"
     << "| sequence | distance (m) | objects | median (mm) | p95 (mm) |\n|---|---|---|---|---|\n";
  for (const auto& seq : sequences) {
    for (const auto& b : by_distance(seq, options.distance_bin)) {
      const Stats s = Stats::of(b.errors);
      md << "| " << seq.name << " | " << fmt(b.lo, 1) << "–" << fmt(b.lo + options.distance_bin, 1) << " | "
         << s.n << " | " << fmt(s.median) << " | " << fmt(s.p95) << " |\n";
    }
  }
  return md.str();
}

std::string summary(const EvalReport& r) {
  std::ostringstream out;
  const Stats g = Stats::of(r.grasp_error_mm), w = Stats::of(r.width_error_mm);
  out << r.name << ": " << r.frames << " frames, accuracy " << pct(r.overall_accuracy());
  for (const auto& [m, row] : r.confusion) out << " [" << m << " " << pct(r.accuracy(m)) << "]";
  out << ", recall " << pct(r.recall()) << ", precision " << pct(r.precision());
  if (r.intent_frames > 0) out << ", intent " << pct(r.intent()) << " of " << r.intent_frames << " frames";
  if (g.n) out << ", grasp error " << fmt(g.median) << " / " << fmt(g.p95) << " mm (median / p95)";
  if (w.n) out << ", width error " << fmt(w.median) << " / " << fmt(w.p95) << " mm";
  out << "\n";
  return out.str();
}

}  // namespace graspflow::eval
