#include "gtmr/interrupt.hpp"

namespace gtmr {

namespace {

// The calling thread's innermost scope and its work since the last check.
struct ThreadState {
  InterruptScope* scope = nullptr;
  std::size_t pending = 0;
};
thread_local ThreadState state;

}  // namespace

InterruptScope::InterruptScope(const std::atomic<bool>* stop, InterruptPoll poll)
    : stop_(stop), poll_(std::move(poll)), outer_(state.scope) {
  if (outer_) outer_->work_ += state.pending;  // the outer scope's work so far is its own
  state.pending = 0;
  state.scope = this;
}

InterruptScope::~InterruptScope() {
  state.scope = outer_;
  state.pending = 0;
}

void poll_interrupt(std::size_t work) {
  ThreadState& s = state;
  s.pending += work;
  if (s.pending < kInterruptBudget) return;
  InterruptScope* const inner = s.scope;
  if (inner) inner->work_ += s.pending;
  s.pending = 0;
  for (InterruptScope* scope = inner; scope; scope = scope->outer_) {
    if (scope->stop_ && scope->stop_->load(std::memory_order_relaxed)) throw Interrupted();
    if (scope->poll_) scope->poll_();
  }
}

}  // namespace gtmr
