#include "gtmr/zero_moment.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "box_slice.hpp"
#include "gtmr/allocation.hpp"
#include "gtmr/zonotope.hpp"

namespace gtmr {

void for_each_slice_vertex(const MatX& M, const VecX& lo, const VecX& hi,
                           const std::function<void(const VecX&)>& visit) {
  const detail::SliceSystem sys = detail::slice_system(M, lo, hi);
  double width = 0.0;
  for (int i : sys.free) width = std::max(width, hi[i] - lo[i]);
  const double tol = 1e-12 * width;
  VecX u = lo;
  detail::FreeVec uN, step;
  detail::SmallVec uB;
  detail::for_each_basis(sys, [&](const detail::SliceBasis& b) {
    const int r = b.r, m = b.m;
    auto basic = [&](int j) { return sys.free[static_cast<std::size_t>(b.basic[static_cast<std::size_t>(j)])]; };
    auto nonbasic = [&](int j) { return sys.free[static_cast<std::size_t>(b.nonbasic[static_cast<std::size_t>(j)])]; };
    // Gray code over the bound patterns of the nonbasic inputs.
    uN.resize(m);
    step.resize(m);
    for (int j = 0; j < m; ++j) {
      uN[j] = lo[nonbasic(j)];
      step[j] = hi[nonbasic(j)] - lo[nonbasic(j)];
    }
    uB = b.x0 - b.K * uN;
    const unsigned long count = 1ul << m;
    for (unsigned long p = 0; p < count; ++p) {
      if (p > 0) {
        const int j = __builtin_ctzl(p);
        const double delta = (uN[j] == lo[nonbasic(j)]) ? step[j] : -step[j];
        uN[j] += delta;
        uB.noalias() -= b.K.col(j) * delta;
      }
      bool ok = true;
      for (int j = 0; j < r && ok; ++j) ok = uB[j] >= lo[basic(j)] - tol && uB[j] <= hi[basic(j)] + tol;
      if (!ok) continue;
      // Recompute the vertex directly: no drift from the incremental updates.
      for (int j = 0; j < m; ++j) u[nonbasic(j)] = uN[j];
      const detail::SmallVec exact = b.x0 - b.K * uN;
      for (int j = 0; j < r; ++j) u[basic(j)] = std::min(std::max(exact[j], lo[basic(j)]), hi[basic(j)]);
      visit(u);
    }
  });
}

void input_bounds(const Platform& p, const std::vector<int>& failed, VecX& lo, VecX& hi) {
  const int n = static_cast<int>(p.rotors.size());
  lo = VecX::Zero(n);
  hi.resize(n);
  for (int i = 0; i < n; ++i) hi[i] = p.rotors[static_cast<std::size_t>(i)].u_max;
  for (int i : failed) {
    if (i < 0 || i >= n)
      throw std::invalid_argument("failed rotor " + std::to_string(i) + ": expected a rotor index in 0.." + std::to_string(n - 1));
    hi[i] = 0.0;
  }
}

Mat3X zero_moment_points(const Platform& p, const std::vector<int>& failed) {
  validate(p);
  VecX lo, hi;
  input_bounds(p, failed, lo, hi);
  const Mat3X F = force_matrix(p);
  const Mat3X M = moment_matrix(p);
  std::vector<Vec3> pts;
  if (numerical_rank(M * hi.asDiagonal()) == 0) {
    // No moment at all: Z0 is the force zonotope.
    const Zonotope3 z = zonotope3(F * hi.asDiagonal());
    return z.vertices;
  }
  for_each_slice_vertex(M, lo, hi, [&](const VecX& u) { pts.push_back(F * u); });
  Mat3X out(3, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) out.col(static_cast<Eigen::Index>(i)) = pts[i];
  return out;
}

Polytope zero_moment_polytope(const Platform& p, const std::vector<int>& failed) {
  return convex_hull(zero_moment_points(p, failed));
}

Polytope zero_moment_polytope_thesis(const Platform& p) {
  validate(p);
  const Mat3X F = force_matrix(p);
  const Mat3X M = moment_matrix(p);
  const int n = static_cast<int>(p.rotors.size());
  VecX umax(n);
  for (int i = 0; i < n; ++i) umax[i] = p.rotors[static_cast<std::size_t>(i)].u_max;
  const double mscale = std::max(M.cwiseAbs().maxCoeff(), 1e-300);
  if ((M * VecX::Ones(n)).cwiseAbs().maxCoeff() > 1e-9 * mscale * n) return Polytope{};  // 1_n not in Ker M
  const MatX E = echelon_kernel_basis(M);
  std::vector<VecX> cols;
  for (Eigen::Index j = 0; j < E.cols(); ++j) {
    VecX c = E.col(j).array() - E.col(j).minCoeff();
    const double ratio = c.cwiseQuotient(umax).maxCoeff();
    if (!(ratio > 1e-12)) continue;
    cols.push_back(c / ratio);
  }
  const int k = static_cast<int>(cols.size());
  Mat3X pts(3, 1l << k);
  for (long s = 0; s < (1l << k); ++s) {
    VecX w = VecX::Zero(n);
    for (int j = 0; j < k; ++j)
      if (s & (1l << j)) w += cols[static_cast<std::size_t>(j)];
    const double ratio = w.cwiseQuotient(umax).maxCoeff();
    if (ratio > 1.0) w /= ratio;
    pts.col(s) = F * w;
  }
  return convex_hull(pts);
}

}  // namespace gtmr
