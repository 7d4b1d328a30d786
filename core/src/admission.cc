#include "admission.h"

namespace graspflow::detail {

namespace flow = oneapi::tbb::flow;

Admission::Admission(flow::graph& graph, const ExecutionSettings& exec, flow::input_node<Token>& input,
                     flow::receiver<Token>& entry, std::function<void(const Token&)> dropped)
    : exec_(exec), entry_(entry), dropped_(std::move(dropped)) {
  // block admits every frame: its admission number is the frame number.
  // latest numbers the frames it admits (admit / release).
  if (exec_.policy == Policy::kBlock) {
    limiter_ = std::make_unique<flow::limiter_node<Token>>(graph, static_cast<std::size_t>(exec_.max_in_flight));
    flow::make_edge(input, *limiter_);
    flow::make_edge(*limiter_, entry_);
  } else {
    admit_ = std::make_unique<flow::function_node<Token, flow::continue_msg>>(
        graph, flow::serial, [this](const Token& t) {
          admit(t);
          return flow::continue_msg();
        });
    flow::make_edge(input, *admit_);
  }
}

void Admission::admit(const Token& t) {
  Token dropped;
  bool admitted = false;
  {
    std::lock_guard lock(mutex_);
    if (in_flight_ < exec_.max_in_flight) {
      ++in_flight_;
      admitted = true;
      t->admitted = next_admitted_++;
    } else {
      dropped = std::move(held_);  // the oldest waiting frame gives way
      held_ = t;
    }
  }
  if (dropped) {
    dropped->dropped = true;
    dropped->error = "graph full (policy latest): a newer frame replaced it";
    dropped_(dropped);
  }
  if (admitted) entry_.try_put(t);
}

void Admission::release() {
  if (exec_.policy == Policy::kBlock) {
    limiter_->decrementer().try_put(flow::continue_msg());
    return;
  }
  Token next;
  {
    std::lock_guard lock(mutex_);
    if (held_) {
      next = std::move(held_);
      next->admitted = next_admitted_++;
    } else {
      --in_flight_;
    }
  }
  if (next) entry_.try_put(next);
}

}  // namespace graspflow::detail
