#include <atomic>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include <catch2/catch.hpp>

#include "gtmr/hover.hpp"
#include "gtmr/interrupt.hpp"
#include "gtmr/platform.hpp"
#include "gtmr/report.hpp"
#include "gtmr/sweep.hpp"
#include "gtmr/zero_moment.hpp"

using namespace gtmr;

namespace {

// A 16-rotor GTMR with rank M = 3: C(16, 3) 2^13 = 4.6 million candidate vertices.
Platform sixteen() {
  GtmrSpec s;
  s.n = 16;
  s.alpha = 30.0 * M_PI / 180.0;
  s.beta = 10.0 * M_PI / 180.0;
  s.kappa = 0.016;
  return make_gtmr(s);
}

// The largest single report of work: a Gray-code block (detail/subsets.hpp).
constexpr std::size_t kLargestReport = 4096;

}  // namespace

TEST_CASE("a set stop flag interrupts Z0 and analyze() at the first check") {
  const Platform p = sixteen();
  const std::atomic<bool> stop{true};
  {
    const InterruptScope scope(&stop);
    REQUIRE_THROWS_AS(zero_moment_polytope(p), Interrupted);
    // The first check came once the budget was reached, not later.
    CHECK(scope.work() >= kInterruptBudget);
    CHECK(scope.work() < kInterruptBudget + kLargestReport);
  }
  {
    const InterruptScope scope(&stop);
    REQUIRE_THROWS_AS(analyze(p), Interrupted);
    CHECK(scope.work() < kInterruptBudget + kLargestReport);
  }
  {
    const InterruptScope scope(&stop);
    REQUIRE_THROWS_AS(static_hover(p), Interrupted);
  }
  // A flag that is not set changes nothing; neither does a scope that ended.
  const std::atomic<bool> go{false};
  double with_scope = 0.0;
  {
    const InterruptScope scope(&go);
    with_scope = zero_moment_polytope(p).volume;
  }
  CHECK(with_scope == zero_moment_polytope(p).volume);
}

TEST_CASE("the host poll runs during a 16-rotor enumeration, every budget of work") {
  const Platform p = sixteen();
  std::vector<std::size_t> between;  // work between consecutive polls
  const InterruptScope* self = nullptr;
  std::size_t last = 0;
  const InterruptScope scope(nullptr, [&] {
    between.push_back(self->work() - last);
    last = self->work();
  });
  self = &scope;
  const double volume = zero_moment_polytope(p).volume;
  const double margin = static_hover(p).margin;
  // 4.6 million candidates, each pass: many budgets of work.
  REQUIRE(between.size() >= 20);
  for (std::size_t w : between) {
    CHECK(w >= kInterruptBudget);
    CHECK(w < kInterruptBudget + kLargestReport);
  }
  CHECK(scope.work() == last);
  CHECK(volume > 0.0);
  CHECK(std::isfinite(margin));
}

TEST_CASE("an exception from the host poll propagates out of the computation") {
  const Platform p = sixteen();
  int calls = 0;
  const InterruptScope scope(nullptr, [&] {
    if (++calls == 3) throw std::runtime_error("host says stop");
  });
  REQUIRE_THROWS_WITH(analyze(p), "host says stop");
  CHECK(calls == 3);
}

TEST_CASE("scopes nest: an outer stop flag reaches code under an inner scope") {
  const std::atomic<bool> stop{true};
  int inner_calls = 0;
  const InterruptScope outer(&stop);
  const InterruptScope inner(nullptr, [&] { ++inner_calls; });
  REQUIRE_THROWS_AS(zero_moment_polytope(sixteen()), Interrupted);
  CHECK(inner_calls == 1);  // the inner scope is checked first
}
