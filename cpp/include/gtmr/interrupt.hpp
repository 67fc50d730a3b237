// Cooperative interruption of long computations (docs/model.md section 8.3).
//
// The loops whose work grows with the rotor count (the zero-moment enumeration, the
// hover-margin pass, the failure cases, the simulation steps, ...) report their work to
// poll_interrupt(). Once a thread has reported a budget of work (about a millisecond)
// since its last check, the check runs: for every InterruptScope installed on the thread,
// innermost first, a set stop flag throws Interrupted and the host poll is called (it may
// throw an exception of its own, e.g. the bindings' KeyboardInterrupt). Without a scope a
// check costs nothing but the counter reset. A check never changes a result: a computation
// either completes exactly as without scopes or throws.
#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <stdexcept>

namespace gtmr {

// Thrown by poll_interrupt() when a scope's stop flag is set. The code that sets the flag
// catches it (the sweep engine); it never carries a result.
class Interrupted : public std::runtime_error {
 public:
  Interrupted() : std::runtime_error("interrupted") {}
};

// The work between two checks, in units of poll_interrupt(): one unit is about one step of
// the Gray-code loops (a few nanoseconds), so a check runs about every millisecond.
constexpr std::size_t kInterruptBudget = std::size_t{1} << 18;

// The host's check, called on the thread of the scope; it may throw to interrupt.
using InterruptPoll = std::function<void()>;

// Installs a stop flag and/or a host poll on the calling thread for its lifetime (RAII;
// scopes nest, the outer ones stay in force). Neither copyable nor movable.
class InterruptScope {
 public:
  explicit InterruptScope(const std::atomic<bool>* stop, InterruptPoll poll = {});
  ~InterruptScope();
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;

  // The work reported on this thread while this scope was the innermost one, up to the
  // last check (the units of poll_interrupt()).
  std::size_t work() const { return work_; }

 private:
  friend void poll_interrupt(std::size_t work);
  const std::atomic<bool>* stop_;
  InterruptPoll poll_;
  InterruptScope* outer_;
  std::size_t work_ = 0;
};

// Reports `work` units done by the calling thread; checks the scopes once the thread's
// unchecked work reaches kInterruptBudget. Throws Interrupted or the host poll's exception.
void poll_interrupt(std::size_t work = 1);

}  // namespace gtmr
