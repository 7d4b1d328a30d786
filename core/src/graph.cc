// Graph loading and execution on tbb::flow::graph.
//
// Each frame is a FrameState shared by every node that works on it. Nodes
// are function_nodes with their declared concurrency; a node with several
// predecessors sits behind a counting join (an unlimited multifunction_node
// that forwards the frame when its last input arrived). The gate is a
// function_node whose body puts the frame to exactly one of its per-mode
// broadcast ports, after telling every gated node how many arrivals the
// chosen branch will bring. When the last active node of a frame finishes,
// the frame goes to a sequencer_node (frame order) and a serial finisher that
// runs the sinks, the profiler and the caller's callback.
#include <oneapi/tbb/flow_graph.h>
#include <oneapi/tbb/task_arena.h>
#include <spdlog/spdlog.h>

#include <filesystem>
#include <thread>

#include "compiled.h"
#include "graspflow/graph.h"
#include "graspflow/registry.h"

namespace graspflow {

using detail::CompiledGraph;
using detail::FrameState;
using detail::now_ns;
using detail::RunState;
namespace flow = oneapi::tbb::flow;

struct FrameValues::Impl {
  const CompiledGraph& g;
  const FrameState& frame;
};

const void* FrameValues::find(const std::string& ref, const char* type) const {
  const auto slash = ref.rfind('/');
  if (slash == std::string::npos)
    throw std::invalid_argument("FrameValues: '" + ref + "' is not 'node/port'");
  std::string node_id = ref.substr(0, slash);
  std::string port = ref.substr(slash + 1);
  // Module outputs ("tabletop/result") are aliases of inner ports; follow them.
  std::tie(node_id, port) = detail::follow_aliases(impl_.g.aliases, {node_id, port});
  auto it = impl_.g.index.find(node_id);
  if (it == impl_.g.index.end())
    throw std::invalid_argument("FrameValues: no node for '" + ref + "'");
  if (it->second == impl_.g.gate) {
    auto merged = impl_.g.merged.find(port);
    if (merged != impl_.g.merged.end()) {  // a branch output: whichever branch ran
      for (const auto& [producer, slot] : merged->second) {
        const detail::RtNode& p = impl_.g.nodes[producer];
        for (std::size_t k = 0; k < p.binding.outputs.size(); ++k)
          if (p.binding.outputs[k].slot == slot && p.spec->outputs()[k].type != type)
            throw std::invalid_argument("FrameValues: '" + ref + "' is " +
                                        p.spec->outputs()[k].type + ", not " + type);
        if (impl_.frame.slots[slot]) return impl_.frame.slots[slot].get();
      }
      return nullptr;
    }
  }
  const detail::RtNode& node = impl_.g.nodes[it->second];
  for (std::size_t k = 0; k < node.binding.outputs.size(); ++k) {
    if (node.binding.outputs[k].name != port) continue;
    if (node.spec->outputs()[k].type != type)
      throw std::invalid_argument("FrameValues: '" + ref + "' is " + node.spec->outputs()[k].type +
                                  ", not " + type);
    return impl_.frame.slots[node.binding.outputs[k].slot].get();
  }
  throw std::invalid_argument("FrameValues: node '" + node.id + "' has no output '" + port + "'");
}

namespace {

using Token = std::shared_ptr<FrameState>;

constexpr int kMaxConsecutiveSourceFailures = 1000;

/// Per-run aggregation, touched only by the serial finisher.
struct Aggregate {
  std::vector<std::vector<double>> latency, wait;
  std::vector<NodeProfile> nodes;
  std::vector<ModeProfile> modes;
  std::vector<std::vector<double>> mode_latency;
  std::vector<double> frame_latency;
  RunReport report;
};

class Executor {
 public:
  Executor(CompiledGraph& g, const RunOptions& options, ExecutionSettings exec)
      : g_(g), options_(options), exec_(exec) {}

  RunReport run() {
    const int threads = exec_.threads > 0 ? exec_.threads
                                          : static_cast<int>(std::thread::hardware_concurrency());
    init_aggregate(threads);
    t0_ = now_ns();
    oneapi::tbb::task_arena arena(std::max(threads, 1));
    arena.execute([&] { run_in_arena(); });
    for (int s : g_.sinks) {
      try {
        static_cast<SinkNode*>(g_.nodes[s].impl.get())->close();
      } catch (const std::exception& e) {
        spdlog::error("sink '{}' failed to close: {}", g_.nodes[s].id, e.what());
        ++agg_.nodes[s].failures;
      }
    }
    return finish_report();
  }

 private:
  // ------------------------------------------------------------ building
  void run_in_arena() {
    flow::graph tg;
    graph_ = &tg;
    const int count = static_cast<int>(g_.nodes.size());
    bodies_.resize(count);
    joins_.resize(count);
    gate_ports_.clear();

    sequencer_ = std::make_unique<flow::sequencer_node<Token>>(
        tg, [](const Token& t) { return static_cast<std::size_t>(t->seq); });
    finisher_ = std::make_unique<flow::function_node<Token, flow::continue_msg>>(
        tg, flow::serial, [this](const Token& t) {
          finish_frame(t);
          return flow::continue_msg();
        });
    flow::make_edge(*sequencer_, *finisher_);

    // Serial, so that frames leave it in admission (= frame) order: a serial,
    // stateful node fed by the source (a low-pass filter) then sees them in
    // frame order whatever the scheduling. Unlimited let two frames in flight
    // overtake each other here under load, and results changed run to run.
    entry_ = std::make_unique<flow::function_node<Token, Token>>(
        tg, flow::serial, [this](Token t) {
          t->timings[g_.source].end_ns = now_ns();  // admitted: successors may start
          if (g_.base_outstanding == 0) complete(t);
          return t;
        });

    for (int n : g_.topo) {
      if (n == g_.source || g_.nodes[n].kind() == NodeKind::kSink) continue;
      make_node(n);
    }
    // Wire: the source's successors hang off the entry, others off their preds.
    for (int n : g_.topo) {
      if (n == g_.source || g_.nodes[n].kind() == NodeKind::kSink) continue;
      for (const detail::Edge& e : g_.nodes[n].preds) {
        if (e.pred == g_.source) flow::make_edge(*entry_, in_port(n));
        else if (e.pred == g_.gate) flow::make_edge(*gate_ports_[e.gate_port], in_port(n));
        else flow::make_edge(*bodies_[e.pred], in_port(n));
      }
    }

    input_ = std::make_unique<flow::input_node<Token>>(
        tg, [this](oneapi::tbb::flow_control& fc) { return pull(fc); });
    if (exec_.policy == Policy::kBlock) {
      limiter_ = std::make_unique<flow::limiter_node<Token>>(
          tg, static_cast<std::size_t>(exec_.max_in_flight));
      flow::make_edge(*input_, *limiter_);
      flow::make_edge(*limiter_, *entry_);
    } else {
      admit_ = std::make_unique<flow::function_node<Token, flow::continue_msg>>(
          tg, flow::serial, [this](const Token& t) {
            admit(t);
            return flow::continue_msg();
          });
      flow::make_edge(*input_, *admit_);
    }
    input_->activate();
    tg.wait_for_all();
    // Nodes unregister from their graph when destroyed: destroy them while it lives.
    admit_.reset();
    limiter_.reset();
    input_.reset();
    gate_ports_.clear();
    joins_.clear();
    bodies_.clear();
    entry_.reset();
    finisher_.reset();
    sequencer_.reset();
    graph_ = nullptr;
  }

  flow::receiver<Token>& in_port(int n) {
    if (joins_[n]) return *joins_[n];
    return *bodies_[n];
  }

  void make_node(int n) {
    detail::RtNode& node = g_.nodes[n];
    const std::size_t concurrency =
        node.spec->concurrency() == Concurrency::kSerial ? flow::serial : flow::unlimited;
    if (node.preds.size() > 1) {
      using Join = flow::multifunction_node<Token, std::tuple<Token>>;
      joins_[n] = std::make_unique<Join>(*graph_, flow::unlimited,
                                         [n](const Token& t, Join::output_ports_type& ports) {
                                           if (t->pending[n].fetch_sub(1) == 1)
                                             std::get<0>(ports).try_put(t);
                                         });
    }
    if (node.kind() == NodeKind::kGate) {
      for (int c = 0; c < g_.num_modes() + 1; ++c)  // one per choice, "none" last
        gate_ports_.push_back(std::make_unique<flow::broadcast_node<Token>>(*graph_));
      bodies_[n] = std::make_unique<flow::function_node<Token, Token>>(
          *graph_, concurrency, [this, n](Token t) {
            run_gate(n, t);
            return t;
          });
    } else {
      bodies_[n] = std::make_unique<flow::function_node<Token, Token>>(
          *graph_, concurrency, [this, n](Token t) {
            run_node(n, t);
            return t;
          });
    }
    if (joins_[n]) flow::make_edge(flow::output_port<0>(*joins_[n]), *bodies_[n]);
  }

  // ------------------------------------------------------------ running
  Token new_frame() {
    auto t = std::make_shared<FrameState>();
    t->seq = next_seq_++;
    t->created_ns = now_ns();
    t->slots.resize(g_.num_slots);
    t->timings.resize(g_.nodes.size());
    t->pending = std::make_unique<std::atomic<int>[]>(g_.nodes.size());
    for (std::size_t n = 0; n < g_.nodes.size(); ++n)
      t->pending[n].store(g_.nodes[n].static_pending + (g_.nodes[n].gated ? 1 : 0));
    t->outstanding.store(g_.base_outstanding);
    return t;
  }

  Token pull(oneapi::tbb::flow_control& fc) {
    if ((options_.stop && options_.stop->load()) ||
        (options_.max_frames && next_seq_ >= *options_.max_frames) ||
        source_failures_ >= kMaxConsecutiveSourceFailures) {
      if (source_failures_ >= kMaxConsecutiveSourceFailures)
        spdlog::error("source '{}' failed {} times in a row; stopping", g_.nodes[g_.source].id,
                      source_failures_);
      fc.stop();
      return {};
    }
    detail::RtNode& src = g_.nodes[g_.source];
    Token t = new_frame();
    detail::NodeTiming& tm = t->timings[g_.source];
    tm.start_ns = t->created_ns;
    Context ctx(*t, src.binding);
    try {
      const bool more = static_cast<SourceNode*>(src.impl.get())->pull(ctx);
      if (!more) {
        --next_seq_;  // no frame: the number is not used
        fc.stop();
        return {};
      }
      tm.state = RunState::kRan;
      source_failures_ = 0;
    } catch (const std::exception& e) {
      t->fail(src.id, e.what());
      tm.state = RunState::kFailed;
      ++source_failures_;
    }
    tm.end_ns = now_ns();
    return t;
  }

  void admit(const Token& t) {
    Token dropped;
    bool admitted = false;
    {
      std::lock_guard lock(admission_mutex_);
      if (in_flight_ < exec_.max_in_flight) {
        ++in_flight_;
        admitted = true;
      } else {
        dropped = std::move(held_);  // the oldest waiting frame gives way
        held_ = t;
      }
    }
    if (dropped) drop(dropped);
    if (admitted) entry_->try_put(t);
  }

  void drop(const Token& t) {
    t->dropped = true;
    t->error = "graph full (policy latest): a newer frame replaced it";
    complete(t);
  }

  void release() {
    if (exec_.policy == Policy::kBlock) {
      limiter_->decrementer().try_put(flow::continue_msg());
      return;
    }
    Token next;
    {
      std::lock_guard lock(admission_mutex_);
      if (held_) next = std::move(held_);
      else --in_flight_;
    }
    if (next) entry_->try_put(next);
  }

  void complete(const Token& t) {
    t->done_ns = now_ns();
    sequencer_->try_put(t);
  }

  void node_done(const Token& t) {
    if (t->outstanding.fetch_sub(1) == 1) complete(t);
  }

  void run_node(int n, const Token& t) {
    detail::RtNode& node = g_.nodes[n];
    detail::NodeTiming& tm = t->timings[n];
    tm.start_ns = now_ns();
    if (t->failed.load()) {
      tm.state = RunState::kSkipped;
    } else {
      Context ctx(*t, node.binding);
      try {
        node.impl->process(ctx);
        tm.state = RunState::kRan;
      } catch (const std::exception& e) {
        t->fail(node.id, e.what());
        tm.state = RunState::kFailed;
      } catch (...) {
        t->fail(node.id, "unknown exception");
        tm.state = RunState::kFailed;
      }
    }
    tm.end_ns = now_ns();
    node_done(t);
  }

  void run_gate(int n, const Token& t) {
    detail::RtNode& node = g_.nodes[n];
    detail::NodeTiming& tm = t->timings[n];
    tm.start_ns = now_ns();
    int choice = -1;
    if (t->failed.load()) {
      tm.state = RunState::kSkipped;
    } else {
      try {
        choice = g_.gate_node()->choose(*t, t->confidence);
        tm.state = RunState::kRan;
      } catch (const std::exception& e) {
        t->fail(node.id, e.what());
        tm.state = RunState::kFailed;
      }
    }
    const int c = choice < 0 ? g_.num_modes() : choice;  // "none" is the last output
    t->choice = choice;
    if (tm.state == RunState::kRan) {
      t->slots[node.binding.outputs[c].slot] = std::make_shared<const GateDecision>(
          GateDecision{g_.choice_name(c), choice, choice < 0 ? 0.0 : t->confidence});
    }
    // Tell the chosen branch how many arrivals to expect, then release it.
    t->outstanding.fetch_add(g_.active_count[c] - 1);
    std::vector<int> ready;  // active nodes no gated predecessor will trigger
    for (int m : g_.gated_nodes) {
      if (!g_.nodes[m].active[c]) continue;
      const int delta = g_.nodes[m].dyn_pending[c] - 1;
      if (t->pending[m].fetch_add(delta) + delta == 0) ready.push_back(m);
    }
    tm.end_ns = now_ns();
    gate_ports_[c]->try_put(t);
    for (int m : ready) bodies_[m]->try_put(t);
    node_done(t);
  }

  // ------------------------------------------------------------ finishing
  void finish_frame(const Token& t) {
    FrameRecord r;
    r.frame = t->seq;
    r.stamp = t->stamp;
    r.mode = t->choice >= 0 ? g_.choice_name(t->choice) : "none";
    r.confidence = t->choice >= 0 ? t->confidence : 0.0;
    r.latency_ms = static_cast<double>(t->done_ns - t->created_ns) * 1e-6;
    if (t->dropped) {
      r.outcome = Outcome::kDropped;
      r.error = t->error;
      r.mode = "none";
    } else if (t->failed.load()) {
      r.outcome = Outcome::kFailed;
      r.failed_node = t->failed_node;
      r.error = t->error;
    } else if (g_.gate >= 0 && t->choice < 0) {
      r.outcome = Outcome::kGated;
    } else {
      r.outcome = Outcome::kProcessed;
    }
    for (int s : g_.sinks) {
      detail::NodeTiming& tm = t->timings[s];
      tm.start_ns = now_ns();
      Context ctx(*t, g_.nodes[s].binding);
      try {
        static_cast<SinkNode*>(g_.nodes[s].impl.get())->consume(r, ctx);
        tm.state = RunState::kRan;
      } catch (const std::exception& e) {
        spdlog::error("frame {}: sink '{}' failed: {}", r.frame, g_.nodes[s].id, e.what());
        tm.state = RunState::kFailed;
      }
      tm.end_ns = now_ns();
    }
    aggregate(t, r);
    try {
      if (options_.on_frame) options_.on_frame(r);
      if (options_.on_frame_values) {
        const FrameValues::Impl view{g_, *t};
        options_.on_frame_values(r, FrameValues(view));
      }
    } catch (const std::exception& e) {
      spdlog::error("frame {}: on_frame callback threw: {}", r.frame, e.what());
    }
    if (!t->dropped) release();
  }

  void init_aggregate(int threads) {
    const std::size_t count = g_.nodes.size();
    agg_.latency.assign(count, {});
    agg_.wait.assign(count, {});
    agg_.nodes.resize(count);
    for (std::size_t n = 0; n < count; ++n) {
      agg_.nodes[n].id = g_.nodes[n].id;
      agg_.nodes[n].type = g_.nodes[n].type;
      agg_.nodes[n].mode = g_.nodes[n].branch;
    }
    const int choices = g_.gate >= 0 ? g_.choices : 0;
    agg_.modes.resize(choices);
    agg_.mode_latency.assign(choices, {});
    for (int c = 0; c < choices; ++c) agg_.modes[c].name = g_.choice_name(c);
    agg_.report.threads = threads;
    agg_.report.policy = exec_.policy == Policy::kBlock ? "block" : "latest";
    agg_.report.max_in_flight = exec_.max_in_flight;
    agg_.report.tracks.push_back("frames");
    for (const auto& n : g_.nodes) agg_.report.tracks.push_back(n.id);
  }

  void aggregate(const Token& t, const FrameRecord& r) {
    RunReport& rep = agg_.report;
    ++rep.frames;
    switch (r.outcome) {
      case Outcome::kProcessed: ++rep.processed; break;
      case Outcome::kGated: ++rep.gated; break;
      case Outcome::kDropped: ++rep.dropped; break;
      case Outcome::kFailed: ++rep.failed; break;
    }
    if (r.outcome == Outcome::kDropped) return;
    agg_.frame_latency.push_back(r.latency_ms);
    const int c = t->choice < 0 ? g_.num_modes() : t->choice;
    for (std::size_t n = 0; n < g_.nodes.size(); ++n) {
      const detail::NodeTiming& tm = t->timings[n];
      NodeProfile& p = agg_.nodes[n];
      const detail::RtNode& node = g_.nodes[n];
      if (tm.state == RunState::kNotRun) {
        if (g_.gate >= 0 && node.gated && !node.active[c]) ++p.not_invoked;
        continue;
      }
      if (tm.state == RunState::kSkipped) {
        ++p.skipped;
        continue;
      }
      ++p.calls;
      if (tm.state == RunState::kFailed) ++p.failures;
      agg_.latency[n].push_back(static_cast<double>(tm.end_ns - tm.start_ns) * 1e-6);
      if (static_cast<int>(n) != g_.source && node.kind() != NodeKind::kSink) {
        std::int64_t ready = 0;
        for (const detail::Edge& e : node.preds)
          ready = std::max(ready, t->timings[e.pred].end_ns);
        if (ready > 0) agg_.wait[n].push_back(static_cast<double>(tm.start_ns - ready) * 1e-6);
      }
      if (options_.trace)
        rep.spans.push_back({static_cast<int>(n) + 1, t->seq,
                             static_cast<double>(tm.start_ns - t0_) * 1e-3,
                             static_cast<double>(tm.end_ns - tm.start_ns) * 1e-3, node.id});
    }
    if (options_.trace)
      rep.spans.push_back({0, t->seq, static_cast<double>(t->created_ns - t0_) * 1e-3,
                           static_cast<double>(t->done_ns - t->created_ns) * 1e-3,
                           "frame " + std::to_string(t->seq) + " " + r.mode});
    if (g_.gate >= 0) {
      ModeProfile& m = agg_.modes[c];
      ++m.frames;
      for (int n : g_.gated_nodes) {
        const RunState s = t->timings[n].state;
        if (s == RunState::kRan || s == RunState::kFailed) ++m.invocations;
      }
      m.avoided += static_cast<std::uint64_t>(g_.gated_nodes.size()) -
                   static_cast<std::uint64_t>(g_.active_count[c]);
      agg_.mode_latency[c].push_back(r.latency_ms);
    }
  }

  RunReport finish_report() {
    RunReport rep = std::move(agg_.report);
    rep.wall_s = static_cast<double>(now_ns() - t0_) * 1e-9;
    rep.fps = rep.wall_s > 0 ? static_cast<double>(rep.frames - rep.dropped) / rep.wall_s : 0;
    rep.frame_latency = LatencyStats::from_samples(std::move(agg_.frame_latency));
    for (std::size_t n = 0; n < agg_.nodes.size(); ++n) {
      agg_.nodes[n].latency = LatencyStats::from_samples(std::move(agg_.latency[n]));
      agg_.nodes[n].queue_wait = LatencyStats::from_samples(std::move(agg_.wait[n]));
    }
    rep.nodes = std::move(agg_.nodes);
    for (std::size_t c = 0; c < agg_.modes.size(); ++c)
      agg_.modes[c].frame_latency = LatencyStats::from_samples(std::move(agg_.mode_latency[c]));
    rep.modes = std::move(agg_.modes);
    return rep;
  }

  CompiledGraph& g_;
  const RunOptions& options_;
  ExecutionSettings exec_;
  flow::graph* graph_ = nullptr;
  std::vector<std::unique_ptr<flow::function_node<Token, Token>>> bodies_;
  std::vector<std::unique_ptr<flow::multifunction_node<Token, std::tuple<Token>>>> joins_;
  std::vector<std::unique_ptr<flow::broadcast_node<Token>>> gate_ports_;
  std::unique_ptr<flow::sequencer_node<Token>> sequencer_;
  std::unique_ptr<flow::function_node<Token, flow::continue_msg>> finisher_;
  std::unique_ptr<flow::function_node<Token, Token>> entry_;
  std::unique_ptr<flow::input_node<Token>> input_;
  std::unique_ptr<flow::limiter_node<Token>> limiter_;
  std::unique_ptr<flow::function_node<Token, flow::continue_msg>> admit_;
  std::uint64_t next_seq_ = 0;
  int source_failures_ = 0;
  std::mutex admission_mutex_;
  int in_flight_ = 0;
  Token held_;
  std::int64_t t0_ = 0;
  Aggregate agg_;
};

std::unique_ptr<Graph::Impl> build(const YAML::Node& root, const std::string& file,
                                   const LoadOptions& options, std::vector<Diagnostic>& diags) {
  detail::GraphDecl decl = detail::read_graph(root, file, options, diags);
  auto impl = std::make_unique<Graph::Impl>();
  if (diags.empty() || !decl.nodes.empty()) detail::build_graph(decl, diags, impl->g);
  return impl;
}

std::unique_ptr<Graph::Impl> load_file(const std::string& path, const LoadOptions& options,
                                       std::vector<Diagnostic>& diags) {
  if (!std::filesystem::exists(path)) {
    diags.push_back({SourceLocation{path, 0, 0}, "", "graph file not found"});
    return nullptr;
  }
  const std::optional<YAML::Node> root = detail::parse_yaml(path, diags);
  if (!root) return nullptr;
  return build(*root, path, options, diags);
}

}  // namespace

Graph::Graph(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Graph::Graph(Graph&&) noexcept = default;
Graph& Graph::operator=(Graph&&) noexcept = default;
Graph::~Graph() = default;

Graph Graph::load(const std::string& path, const LoadOptions& options) {
  std::vector<Diagnostic> diags;
  auto impl = load_file(path, options, diags);
  if (!diags.empty()) throw GraphError(std::move(diags));
  return Graph(std::move(impl));
}

Graph Graph::from_string(const std::string& yaml, const LoadOptions& options,
                         const std::string& base_dir) {
  std::vector<Diagnostic> diags;
  const std::string file = (std::filesystem::path(base_dir) / "<string>").string();
  const std::optional<YAML::Node> root = detail::parse_yaml(file, diags, "", &yaml);
  if (!root) throw GraphError(std::move(diags));
  auto impl = build(*root, file, options, diags);
  if (!diags.empty()) throw GraphError(std::move(diags));
  return Graph(std::move(impl));
}

std::vector<Diagnostic> Graph::validate(const std::string& path, const LoadOptions& options) {
  std::vector<Diagnostic> diags;
  load_file(path, options, diags);
  return diags;
}

RunReport Graph::run(const RunOptions& options) {
  // The run owns the nodes' state: every run after the first gets fresh
  // instances, built from the parameters validated at load (the gate holds
  // only immutable rules and is kept).
  if (impl_->runs++ > 0) {
    for (auto& n : impl_->g.nodes) {
      if (n.kind() == NodeKind::kGate) continue;
      try {
        n.impl = n.factory();
      } catch (const std::exception& e) {
        throw std::runtime_error("node '" + n.id + "' cannot be constructed for another run: " +
                                 e.what());
      }
    }
  }
  ExecutionSettings exec = options.execution.value_or(impl_->g.execution);
  Executor executor(impl_->g, options, exec);
  return executor.run();
}

const ExecutionSettings& Graph::execution() const { return impl_->g.execution; }

std::vector<std::string> Graph::node_ids() const {
  std::vector<std::string> out;
  for (const auto& n : impl_->g.nodes) out.push_back(n.id);
  return out;
}

std::vector<std::string> Graph::modes() const {
  const auto* gate = impl_->g.gate_node();
  return gate ? gate->names() : std::vector<std::string>{};
}

}  // namespace graspflow
