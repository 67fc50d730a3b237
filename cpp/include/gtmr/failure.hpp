// Rotor failures (docs/model.md section 5): a failure set S forces u_i = 0 for i in S.
#pragma once

#include <vector>

#include "gtmr/allocation.hpp"
#include "gtmr/hover.hpp"
#include "gtmr/platform.hpp"

namespace gtmr {

struct FailureCase {
  std::vector<int> failed;  // 0-based rotor indices
  int rank_F = 0, rank_M = 0, rank_W = 0;
  bool level_hover = false;
  bool hoverable = false;
  double hover_margin = 0.0;  // [unit input]
  double max_force = 0.0;     // max |f| over Z0 [N]
  double z0_volume = 0.0;     // [N^3]
  double tilt_max = 0.0;      // [rad], NaN without level hover
  double tilt_omni = 0.0;     // [rad], NaN without level hover
};

// All subsets of {0..n-1} of size k, in lexicographic order.
std::vector<std::vector<int>> failure_sets(int n, int k);

// Ranks, hoverability and margin, Z0 and tilt limits with the rotors in `failed` off.
FailureCase analyze_failure(const Platform& platform, const std::vector<int>& failed, int tilt_grid = kDefaultTiltGrid);

// True when the platform stays statically hoverable for every failure set of size k.
bool robust_to_failures(const Platform& platform, int k);

namespace detail {
// The same on a normalized platform (results in physical units).
FailureCase analyze_failure(const Normalized& platform, const std::vector<int>& failed, int tilt_grid);
bool robust_to_failures(const Normalized& platform, int k);
}  // namespace detail

}  // namespace gtmr
