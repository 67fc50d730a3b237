// Internal: the one enumerator of k-subsets (failure sets, zonotope determinants, bases of
// the zero-moment slice) and the Gray-code order of bound patterns (slice vertices, the
// hover margin's basic solutions).
#pragma once

#include <cstddef>
#include <numeric>
#include <type_traits>
#include <vector>

namespace gtmr::detail {

// Calls visit(idx) for every k-subset of {0..n-1} in lexicographic order; idx holds the k
// indices in increasing order (the same vector every call, so no allocation per subset).
// k = 0 visits the empty set once; k < 0 or k > n visits nothing. A visit returning bool
// ends the enumeration by returning false.
template <class Visit>
void for_each_subset(int n, int k, Visit&& visit) {
  if (k < 0 || k > n) return;
  std::vector<int> idx(static_cast<std::size_t>(k));
  std::iota(idx.begin(), idx.end(), 0);
  while (true) {
    if constexpr (std::is_same_v<std::invoke_result_t<Visit&, const std::vector<int>&>, bool>) {
      if (!visit(static_cast<const std::vector<int>&>(idx))) return;
    } else {
      visit(static_cast<const std::vector<int>&>(idx));
    }
    int i = k - 1;
    while (i >= 0 && idx[static_cast<std::size_t>(i)] == n - k + i) --i;
    if (i < 0) return;
    ++idx[static_cast<std::size_t>(i)];
    for (int j = i + 1; j < k; ++j) idx[static_cast<std::size_t>(j)] = idx[static_cast<std::size_t>(j - 1)] + 1;
  }
}

// Bound patterns p = 0 .. 2^m - 1 in Gray-code order: pattern p >= 1 differs from p - 1 in
// one input, `bit`, which moves to its upper bound when `to_upper` (else to its lower one).
// Pattern 0 has every input at its lower bound.
struct GrayStep {
  int bit;
  bool to_upper;
};
inline GrayStep gray_step(unsigned long p) {
  const int bit = __builtin_ctzl(p);
  return {bit, (((p ^ (p >> 1)) >> bit) & 1ul) != 0};
}

// The Gray-code loops report their work to poll_interrupt() (gtmr/interrupt.hpp) once per
// this many patterns: at pattern p with (p & (kGrayPollSteps - 1)) == 0, the patterns up to
// the next report, gray_poll_work(p, count) of them.
constexpr unsigned long kGrayPollSteps = 4096;
inline bool gray_poll_due(unsigned long p) { return (p & (kGrayPollSteps - 1)) == 0; }
inline std::size_t gray_poll_work(unsigned long p, unsigned long count) {
  return static_cast<std::size_t>(count - p < kGrayPollSteps ? count - p : kGrayPollSteps);
}

}  // namespace gtmr::detail
