// A long C++ call from Python: the GIL released, and Python's signal handlers run from the
// core's interruption checks (gtmr/interrupt.hpp), so that Ctrl-C (KeyboardInterrupt) or a
// handler's exception stops the computation within about a millisecond of work and
// surfaces as that Python exception.
#pragma once

#include <cstdio>
#include <cstdlib>

#include <pybind11/pybind11.h>

#include "gtmr/interrupt.hpp"

namespace gtmr_bindings {

// For tests that signal a running computation (tests/python/test_interrupt.py): when the
// environment variable GTMR_TEST_POLL_FILE names a file, the first poll of the process
// creates it, so that a signal sent once it exists arrives while C++ computes. Under the GIL.
inline void announce_first_poll() {
  static bool announced = false;
  if (announced) return;
  announced = true;
  if (const char* path = std::getenv("GTMR_TEST_POLL_FILE"))
    if (std::FILE* f = std::fopen(path, "w")) std::fclose(f);
}

// Runs Python's pending signal handlers (taking the GIL); throws their exception.
inline void check_python_signals() {
  pybind11::gil_scoped_acquire gil;
  announce_first_poll();
  if (PyErr_CheckSignals() != 0) throw pybind11::error_already_set();
}

// Python's main thread (set when the module is imported, module.cpp): the only thread that
// runs signal handlers, so the only one worth polling from.
inline unsigned long python_main_thread = 0;

// For the lifetime of the object: the GIL released and, on Python's main thread,
// check_python_signals() as the host poll (elsewhere there is nothing to run, and taking the
// GIL every millisecond would only hold up the other threads).
class LongCall {
 public:
  LongCall() : LongCall(PyThread_get_thread_ident() == python_main_thread) {}

 private:
  explicit LongCall(bool poll) : scope_(nullptr, poll ? gtmr::InterruptPoll(&check_python_signals) : nullptr) {}

  pybind11::gil_scoped_release release_;  // first in, last out: the scope ends with the GIL released
  gtmr::InterruptScope scope_;
};

}  // namespace gtmr_bindings
