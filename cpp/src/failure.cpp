#include "gtmr/failure.hpp"

#include <numeric>
#include <stdexcept>
#include <string>

#include "gtmr/allocation.hpp"
#include "gtmr/hover.hpp"
#include "gtmr/zero_moment.hpp"

namespace gtmr {

std::vector<std::vector<int>> failure_sets(int n, int k) {
  if (k < 0 || k > n) throw std::invalid_argument("failure set size " + std::to_string(k) + ": expected 0.." + std::to_string(n));
  std::vector<std::vector<int>> out;
  std::vector<int> idx(static_cast<std::size_t>(k));
  std::iota(idx.begin(), idx.end(), 0);
  while (true) {
    out.push_back(idx);
    int i = k - 1;
    while (i >= 0 && idx[static_cast<std::size_t>(i)] == n - k + i) --i;
    if (i < 0) return out;
    ++idx[static_cast<std::size_t>(i)];
    for (int j = i + 1; j < k; ++j) idx[static_cast<std::size_t>(j)] = idx[static_cast<std::size_t>(j - 1)] + 1;
  }
}

FailureCase analyze_failure(const Platform& p, const std::vector<int>& failed, int tilt_grid) {
  FailureCase c;
  c.failed = failed;
  VecX lo, hi;
  input_bounds(p, failed, lo, hi);
  const VecX working = (hi.array() > 0.0).cast<double>();
  const Mat6X W = wrench_matrix(p) * working.asDiagonal();  // failed columns vanish
  c.rank_F = numerical_rank(W.topRows<3>());
  c.rank_M = numerical_rank(W.bottomRows<3>());
  c.rank_W = numerical_rank(W);
  const StaticHover sh = static_hover(p, failed, false);
  c.hoverable = sh.hoverable;
  c.hover_margin = sh.margin;
  const Polytope z0 = zero_moment_polytope(p, failed);
  c.z0_volume = z0.volume;
  c.max_force = z0.vertices.cols() > 0 ? z0.vertices.colwise().norm().maxCoeff() : 0.0;
  const double fh = hover_force(p);
  c.level_hover = level_hover(z0, fh);
  const TiltLimits t = tilt_limits(z0, fh, tilt_grid);
  c.tilt_max = t.tilt_max;
  c.tilt_omni = t.tilt_omni;
  return c;
}

bool robust_to_failures(const Platform& p, int k) {
  validate(p);
  const Mat3X F = force_matrix(p), M = moment_matrix(p);
  const double fh = hover_force(p);
  VecX lo, umax;
  input_bounds(p, {}, lo, umax);
  for (const auto& s : failure_sets(static_cast<int>(p.rotors.size()), k)) {
    VecX bounds = umax;
    for (int i : s) bounds[i] = 0.0;
    if (!detail::static_hover(F, M, bounds, fh).hoverable) return false;
  }
  return true;
}

}  // namespace gtmr
