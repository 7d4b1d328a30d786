// The executor: one run of a compiled graph on a tbb::flow::graph.
//
// Each frame is a FrameState shared by every node that works on it. Nodes
// are function_nodes with their declared concurrency; a node with several
// predecessors sits behind a counting join (an unlimited multifunction_node
// that forwards the frame when its last input arrived). The gate is a
// function_node whose body puts the frame to exactly one of its per-choice
// broadcast ports, after telling every gated node how many arrivals the
// chosen branch will bring. When the last active node of a frame finishes,
// the frame goes to a sequencer_node (frame order) and a serial finisher that
// runs the sinks, the statistics and the caller's callback. Admission (how
// many frames are in flight, and which give way) is admission.h's job; the
// statistics are run_stats.h's.
#include "executor.h"

#include <oneapi/tbb/task_arena.h>
#include <spdlog/spdlog.h>

#include <optional>
#include <thread>

#include "admission.h"
#include "run_stats.h"

namespace graspflow::detail {

namespace flow = oneapi::tbb::flow;

namespace {

constexpr int kMaxConsecutiveSourceFailures = 1000;

class Executor {
 public:
  Executor(CompiledGraph& g, const RunOptions& options, ExecutionSettings exec)
      : g_(g), options_(options), exec_(exec) {}

  RunReport run() {
    const int threads = exec_.threads > 0 ? exec_.threads
                                          : static_cast<int>(std::thread::hardware_concurrency());
    t0_ = now_ns();
    for (int s : g_.sinks) static_cast<SinkNode*>(g_.nodes[s].impl.get())->start();
    stats_.emplace(g_, exec_, threads, options_.trace, options_.on_span, t0_);
    oneapi::tbb::task_arena arena(std::max(threads, 1));
    arena.execute([&] { run_in_arena(); });
    for (int s : g_.sinks) {
      try {
        static_cast<SinkNode*>(g_.nodes[s].impl.get())->close();
      } catch (const std::exception& e) {
        spdlog::error("sink '{}' failed to close: {}", g_.nodes[s].id, e.what());
        stats_->sink_close_failed(s);
      }
    }
    RunReport report = stats_->finish();
    report.source_gave_up = gave_up_;
    return report;
  }

 private:
  // ------------------------------------------------------------ building
  void run_in_arena() {
    flow::graph tg;
    graph_ = &tg;
    const int count = static_cast<int>(g_.nodes.size());
    bodies_.resize(count);
    joins_.resize(count);
    ordered_.resize(count);
    gate_ports_.clear();
    next_order_.assign(count, 0);
    // Serial nodes behind the gate get their frames in order when the gate
    // numbers them, which it can only do running in frame order itself.
    // A switching policy remembers earlier decisions: it too needs frame order.
    const GateNode* gate = g_.gate_node();
    if (gate != nullptr && gate->switches())
      switch_.emplace(gate->switching(), gate->min_confidence());
    gate_in_order_ = switch_.has_value();
    for (int m : g_.gated_nodes)
      if (g_.nodes[m].spec->concurrency() == Concurrency::kSerial) gate_in_order_ = true;

    sequencer_ = std::make_unique<flow::sequencer_node<Token>>(
        tg, [](const Token& t) { return static_cast<std::size_t>(t->seq); });
    finisher_ = std::make_unique<flow::function_node<Token, flow::continue_msg>>(
        tg, flow::serial, [this](const Token& t) {
          finish_frame(t);
          return flow::continue_msg();
        });
    flow::make_edge(*sequencer_, *finisher_);

    // The frames' way in from admission (serial: one bookkeeping step a frame).
    // Frames may overtake each other on the way here; every serial node
    // outside the branches puts them back in order with a sequencer of its own
    // (make_node).
    entry_ = std::make_unique<flow::function_node<Token, Token>>(
        tg, flow::serial, [this](Token t) {
          t->admitted_ns = now_ns();  // successors may start (the source's body ended before)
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
    admission_.emplace(tg, exec_, *input_, *entry_, [this](const Token& t) { complete(t); });
    input_->activate();
    tg.wait_for_all();
    // Nodes unregister from their graph when destroyed: destroy them while it lives.
    admission_.reset();
    input_.reset();
    gate_ports_.clear();
    joins_.clear();
    ordered_.clear();
    bodies_.clear();
    entry_.reset();
    finisher_.reset();
    sequencer_.reset();
    graph_ = nullptr;
  }

  flow::receiver<Token>& in_port(int n) {
    if (joins_[n]) return *joins_[n];
    if (ordered_[n]) return *ordered_[n];
    return *bodies_[n];
  }

  void make_node(int n) {
    detail::RtNode& node = g_.nodes[n];
    const bool serial = node.spec->concurrency() == Concurrency::kSerial ||
                        (node.kind() == NodeKind::kGate && gate_in_order_);
    const std::size_t concurrency = serial ? flow::serial : flow::unlimited;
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
    // A serial node sees its frames in frame order: a sequencer in front
    // gives them to it by number. Frames leave a node's successors' queues in
    // the order its tasks finish, and under load one frame fell 15 places
    // behind before reaching a serial running sum. Outside the branches a
    // node sees every admitted frame (numbered by admission); behind the gate
    // only its branch's, numbered by the gate (run_gate).
    if (serial) {
      const bool block = exec_.policy == Policy::kBlock;
      const bool by_gate = node.gated;
      ordered_[n] = std::make_unique<flow::sequencer_node<Token>>(
          *graph_, [block, by_gate, n](const Token& t) {
            return static_cast<std::size_t>(by_gate ? t->order[n] : (block ? t->seq : t->admitted));
          });
      flow::make_edge(*ordered_[n], *bodies_[n]);
    }
    flow::receiver<Token>& body_in = ordered_[n] ? static_cast<flow::receiver<Token>&>(*ordered_[n])
                                                 : static_cast<flow::receiver<Token>&>(*bodies_[n]);
    if (joins_[n]) flow::make_edge(flow::output_port<0>(*joins_[n]), body_in);
  }

  // ------------------------------------------------------------ running
  Token new_frame() {
    auto t = std::make_shared<FrameState>();
    t->seq = next_seq_++;
    t->created_ns = now_ns();
    t->slots.resize(g_.num_slots);
    t->timings.resize(g_.nodes.size());
    t->pending = std::make_unique<std::atomic<int>[]>(g_.nodes.size());
    if (gate_in_order_) t->order.resize(g_.nodes.size());
    for (std::size_t n = 0; n < g_.nodes.size(); ++n)
      t->pending[n].store(g_.nodes[n].static_pending + (g_.nodes[n].gated ? 1 : 0));
    t->outstanding.store(g_.base_outstanding);
    return t;
  }

  Token pull(oneapi::tbb::flow_control& fc) {
    if ((options_.stop && options_.stop->load()) ||
        (options_.max_frames && next_seq_ >= *options_.max_frames) ||
        source_failures_ >= kMaxConsecutiveSourceFailures) {
      if (source_failures_ >= kMaxConsecutiveSourceFailures) {
        spdlog::error("source '{}' failed {} times in a row; stopping", g_.nodes[g_.source].id,
                      source_failures_);
        gave_up_ = true;
      }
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
      tm.start_ns = t->created_ns;  // later when the source waited for the frame's time (Context::arrived)
      if (!more) {
        --next_seq_;  // no frame: the number is not used
        fc.stop();
        return {};
      }
      tm.state = RunState::kRan;
      source_failures_ = 0;
    } catch (const SourceGone& e) {
      spdlog::error("source '{}': {}", src.id, e.what());
      gave_up_ = true;
      --next_seq_;  // no frame
      fc.stop();
      return {};
    } catch (const std::exception& e) {
      t->fail(src.id, e.what());
      tm.state = RunState::kFailed;
      ++source_failures_;
    }
    tm.end_ns = now_ns();
    return t;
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
        const GateNode& gate = *g_.gate_node();
        const GateNode::Scores s = gate.score(*t);
        const int decided = switch_ ? switch_->update(t->stamp, s.raw, s.scores, s.blind, s.clearance) : s.raw;
        // A held mode whose rule did not apply has no evidence: no branch runs.
        choice = decided >= 0 && s.scores[decided] ? decided : -1;
        gate.keep_evidence_of(*t, choice);
        t->decided = decided;
        t->confidence = choice >= 0 ? *s.scores[choice] : 0.0;
        t->raw = s.raw;
        t->raw_confidence = s.raw >= 0 ? *s.scores[s.raw] : 0.0;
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
      if (ordered_[m]) t->order[m] = next_order_[m]++;  // in frame order: the gate is sequenced
      const int delta = g_.nodes[m].dyn_pending[c] - 1;
      if (t->pending[m].fetch_add(delta) + delta == 0) ready.push_back(m);
    }
    tm.end_ns = now_ns();
    gate_ports_[c]->try_put(t);
    for (int m : ready) {
      if (ordered_[m]) ordered_[m]->try_put(t);
      else bodies_[m]->try_put(t);
    }
    node_done(t);
  }

  // ------------------------------------------------------------ finishing
  void finish_frame(const Token& t) {
    FrameRecord r;
    r.frame = t->seq;
    r.stamp = t->stamp;
    r.mode = t->decided >= 0 ? g_.choice_name(t->decided) : "none";
    r.confidence = t->decided >= 0 ? t->confidence : 0.0;
    r.raw_mode = t->raw >= 0 ? g_.choice_name(t->raw) : "none";
    r.raw_confidence = t->raw >= 0 ? t->raw_confidence : 0.0;
    r.latency_ms = static_cast<double>(t->done_ns - t->created_ns) * 1e-6;
    if (t->dropped) {
      r.outcome = Outcome::kDropped;
      r.error = t->error;
      r.mode = r.raw_mode = "none";
    } else if (t->failed.load()) {
      r.outcome = Outcome::kFailed;
      r.failed_node = t->failed_node;
      r.error = t->error;
      // The first failures say why on the log (the JSONL's `error` keeps
      // every one); a recording of garbage must not flood it.
      if (failures_logged_ < kLoggedFailures) {
        spdlog::error("frame {}: node '{}' failed: {}", r.frame, r.failed_node, r.error);
        if (++failures_logged_ == kLoggedFailures)
          spdlog::error("further frame failures are counted, not logged (each is in the results' error field)");
      }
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
    stats_->add(*t, r);
    try {
      if (options_.on_frame) options_.on_frame(r);
      if (options_.on_frame_values) {
        const FrameValues::Impl view{g_, *t};
        options_.on_frame_values(r, FrameValues(view));
      }
    } catch (const std::exception& e) {
      spdlog::error("frame {}: on_frame callback threw: {}", r.frame, e.what());
    }
    if (!t->dropped) admission_->release();
  }

  CompiledGraph& g_;
  const RunOptions& options_;
  ExecutionSettings exec_;
  flow::graph* graph_ = nullptr;
  std::vector<std::unique_ptr<flow::function_node<Token, Token>>> bodies_;
  std::vector<std::unique_ptr<flow::multifunction_node<Token, std::tuple<Token>>>> joins_;
  std::vector<std::unique_ptr<flow::sequencer_node<Token>>> ordered_;  ///< per serial node, or null
  std::vector<std::uint64_t> next_order_;  ///< per serial node behind the gate: the next number
  bool gate_in_order_ = false;             ///< the gate runs serially, in frame order
  std::optional<ModeSwitch> switch_;       ///< the gate's switching state, this run
  std::vector<std::unique_ptr<flow::broadcast_node<Token>>> gate_ports_;
  std::unique_ptr<flow::sequencer_node<Token>> sequencer_;
  std::unique_ptr<flow::function_node<Token, flow::continue_msg>> finisher_;
  std::unique_ptr<flow::function_node<Token, Token>> entry_;
  std::unique_ptr<flow::input_node<Token>> input_;
  std::optional<Admission> admission_;
  std::uint64_t next_seq_ = 0;
  int source_failures_ = 0;
  static constexpr int kLoggedFailures = 5;  ///< frame failures logged (finish_frame, serial)
  int failures_logged_ = 0;
  bool gave_up_ = false;  // stopped after kMaxConsecutiveSourceFailures
  std::int64_t t0_ = 0;
  std::optional<detail::RunStats> stats_;
};

}  // namespace

RunReport execute(CompiledGraph& g, const RunOptions& options, ExecutionSettings exec) {
  Executor executor(g, options, exec);
  return executor.run();
}

}  // namespace graspflow::detail
