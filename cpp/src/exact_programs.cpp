#include "detail/exact_programs.hpp"

#include <algorithm>
#include <limits>

#include <CGAL/Gmpzf.h>
#include <CGAL/QP_functions.h>
#include <CGAL/QP_models.h>

namespace gtmr::detail {

CGAL::Quadratic_program_options bland_pricing() {
  CGAL::Quadratic_program_options options;
  options.set_pricing_strategy(CGAL::QP_BLAND);
  return options;
}

bool margin_lp(const MatX& E, const VecX& e, const VecX& umax, double& t, VecX& u) {
  const int n = static_cast<int>(umax.size());
  std::vector<int> work;
  for (int i = 0; i < n; ++i)
    if (umax[i] > 0.0) work.push_back(i);
  const int nw = static_cast<int>(work.size());
  if (nw == 0) return false;

  using Program = CGAL::Quadratic_program<double>;
  Program lp(CGAL::SMALLER, false, 0.0, false, 0.0);
  const int T = nw;  // variable index of t
  double t_hi = std::numeric_limits<double>::infinity();
  int row = 0;
  for (Eigen::Index k = 0; k < E.rows(); ++k, ++row) {
    for (int j = 0; j < nw; ++j) lp.set_a(j, row, E(k, work[static_cast<std::size_t>(j)]));
    lp.set_b(row, e[k]);
    lp.set_r(row, CGAL::EQUAL);
  }
  for (int j = 0; j < nw; ++j) {
    const double ub = umax[work[static_cast<std::size_t>(j)]];
    t_hi = std::min(t_hi, 0.5 * ub);
    lp.set_a(T, row, 1.0);  // t - u_j <= 0
    lp.set_a(j, row, -1.0);
    lp.set_b(row++, 0.0);
    lp.set_a(T, row, 1.0);  // t + u_j <= u_max
    lp.set_a(j, row, 1.0);
    lp.set_b(row++, ub);
  }
  lp.set_u(T, true, t_hi);  // t is free below: the bounds may widen without limit
  lp.set_c(T, -1.0);
  const CGAL::Quadratic_program_solution<CGAL::Gmpzf> s =
      CGAL::solve_linear_program(lp, CGAL::Gmpzf(), bland_pricing());
  if (!s.is_optimal()) return false;
  u = VecX::Zero(n);
  auto it = s.variable_values_begin();
  for (int j = 0; j < nw; ++j, ++it) u[work[static_cast<std::size_t>(j)]] = CGAL::to_double(*it);
  t = CGAL::to_double(*it);
  return true;
}

namespace {
using QPSolution = CGAL::Quadratic_program_solution<CGAL::Gmpzf>;

// The exact QP with Bland's pricing; at an optimum, u gets its first n variables.
QPSolution solve_qp(const CGAL::Quadratic_program<double>& qp, int n, VecX& u) {
  QPSolution s = CGAL::solve_quadratic_program(qp, CGAL::Gmpzf(), bland_pricing());
  if (!s.is_optimal()) return s;
  u.resize(n);
  auto it = s.variable_values_begin();
  for (int i = 0; i < n; ++i, ++it) u[i] = CGAL::to_double(*it);
  return s;
}
}  // namespace

bool nearest_force_input(const Mat3X& F, const MatX& N, const VecX& lo, const VecX& hi, VecX& u) {
  const int n = static_cast<int>(lo.size()), r = static_cast<int>(N.rows());
  using Program = CGAL::Quadratic_program<double>;
  Program qp(CGAL::EQUAL, false, 0.0, false, 0.0);
  for (int k = 0; k < r; ++k) {
    for (int i = 0; i < n; ++i) qp.set_a(i, k, N(k, i));
    qp.set_b(k, 0.0);
  }
  for (int k = 0; k < 3; ++k) {
    for (int i = 0; i < n; ++i) qp.set_a(i, r + k, F(k, i));
    qp.set_a(n + k, r + k, -1.0);
    qp.set_b(r + k, 0.0);
    qp.set_d(n + k, n + k, 2.0);  // CGAL's objective is x^T D x with 2D given: f^T f
  }
  for (int i = 0; i < n; ++i) {
    qp.set_l(i, true, lo[i]);
    qp.set_u(i, true, hi[i]);
  }
  return solve_qp(qp, n, u).is_optimal();
}

bool least_effort_qp(const MatX& E, const VecX& e, const VecX& umax, const VecX& weight, const VecX& u_ref, VecX& u,
                     double& objective, double widen) {
  const int n = static_cast<int>(umax.size());
  using Program = CGAL::Quadratic_program<double>;
  // Variables u; objective u^T D u + c^T u + c0 with CGAL's 2D given (D = diag(weight)).
  Program qp(CGAL::EQUAL, true, 0.0, true, 0.0);
  for (Eigen::Index k = 0; k < E.rows(); ++k) {
    for (int i = 0; i < n; ++i) qp.set_a(i, static_cast<int>(k), E(k, i));
    qp.set_b(static_cast<int>(k), e[k]);
  }
  double c0 = 0.0;
  for (int i = 0; i < n; ++i) {
    const bool working = umax[i] > 0.0;
    if (working && widen > 0.0) qp.set_l(i, true, -widen);
    qp.set_u(i, true, working ? umax[i] + widen : 0.0);
    qp.set_d(i, i, 2.0 * weight[i]);
    qp.set_c(i, -2.0 * weight[i] * u_ref[i]);
    c0 += weight[i] * u_ref[i] * u_ref[i];
  }
  qp.set_c0(c0);
  const QPSolution s = solve_qp(qp, n, u);
  if (!s.is_optimal()) return false;
  objective = CGAL::to_double(s.objective_value());
  return true;
}

}  // namespace gtmr::detail

namespace gtmr::detail {

bool linear_range(const MatX& E, const VecX& e, const VecX& umax, const VecX& c, double& lo, double& hi) {
  const int n = static_cast<int>(umax.size());
  using Program = CGAL::Quadratic_program<double>;
  Program lp(CGAL::EQUAL, true, 0.0, true, 0.0);
  for (Eigen::Index k = 0; k < E.rows(); ++k) {
    for (int i = 0; i < n; ++i) lp.set_a(i, static_cast<int>(k), E(k, i));
    lp.set_b(static_cast<int>(k), e[k]);
  }
  for (int i = 0; i < n; ++i) lp.set_u(i, true, std::max(umax[i], 0.0));
  for (const double sign : {1.0, -1.0}) {
    for (int i = 0; i < n; ++i) lp.set_c(i, sign * c[i]);
    const CGAL::Quadratic_program_solution<CGAL::Gmpzf> s =
        CGAL::solve_linear_program(lp, CGAL::Gmpzf(), bland_pricing());
    if (!s.is_optimal()) return false;
    (sign > 0 ? lo : hi) = sign * CGAL::to_double(s.objective_value());
  }
  return true;
}

}  // namespace gtmr::detail
