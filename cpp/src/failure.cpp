#include "gtmr/failure.hpp"

#include <stdexcept>
#include <string>

#include "detail/box_slice.hpp"
#include "detail/hover_decision.hpp"
#include "detail/subsets.hpp"
#include "gtmr/allocation.hpp"
#include "gtmr/hover.hpp"
#include "gtmr/interrupt.hpp"
#include "gtmr/zero_moment.hpp"

namespace gtmr {

namespace {
void check_failure_set_size(int n, int k) {
  if (k < 0 || k > n)
    throw std::invalid_argument("failure set size " + std::to_string(k) + ": expected 0.." + std::to_string(n));
}
}  // namespace

std::vector<std::vector<int>> failure_sets(int n, int k) {
  check_failure_set_size(n, k);
  std::vector<std::vector<int>> out;
  std::size_t count = 1;  // C(n, k), exactly: each partial product is a binomial coefficient
  for (int i = 1; i <= k; ++i) count = count * static_cast<std::size_t>(n - k + i) / static_cast<std::size_t>(i);
  out.reserve(count);
  detail::for_each_subset(n, k, [&](const std::vector<int>& s) {
    poll_interrupt(s.size() + 1);
    out.push_back(s);
  });
  return out;
}

FailureCase detail::analyze_failure(const Normalized& q, const std::vector<int>& failed, int tilt_grid) {
  FailureCase c;
  c.failed = failed;
  VecX umax = q.u_max;
  for (int i : failed) umax[i] = 0.0;
  const Ranks r = ranks(q.F, q.M, umax);  // failed columns vanish
  c.rank_F = r.F;
  c.rank_M = r.M;
  c.rank_W = r.W;
  const StaticHover sh = static_hover(q.F, q.M, umax, q.hover_force);
  c.hoverable = sh.hoverable;
  c.hover_margin = sh.margin * q.scales.input;
  const Polytope z0 = zero_moment_polytope(q.F, q.M, umax);
  const double f = q.scales.force;
  c.z0_volume = z0.volume * f * f * f;
  c.max_force = z0.vertices.cols() > 0 ? z0.vertices.colwise().norm().maxCoeff() * f : 0.0;
  c.level_hover = level_hover(z0, q.hover_force);
  const TiltLimits t = tilt_limits(z0, q.hover_force, tilt_grid);
  c.tilt_max = t.tilt_max;
  c.tilt_omni = t.tilt_omni;
  return c;
}

FailureCase analyze_failure(const Platform& p, const std::vector<int>& failed, int tilt_grid) {
  return detail::analyze_failure(detail::normalize(p, failed), failed, tilt_grid);
}

bool detail::robust_to_failures(const Normalized& q, int k) {
  // A failure removes columns: every set's slice system comes from the full one's.
  const int n = static_cast<int>(q.u_max.size());
  check_failure_set_size(n, k);
  const SliceSystem full = slice_system(q.M, VecX::Zero(n), q.u_max);
  bool robust = true;
  VecX bounds;
  detail::for_each_subset(n, k, [&](const std::vector<int>& s) {
    poll_interrupt(q.u_max.size());
    bounds = q.u_max;
    for (int i : s) bounds[i] = 0.0;
    robust = hoverable(q.F, q.M, bounds, q.hover_force, failure_slice_system(q.M, bounds, full));
    return robust;
  });
  return robust;
}

bool robust_to_failures(const Platform& p, int k) { return detail::robust_to_failures(detail::normalize(p), k); }

}  // namespace gtmr
