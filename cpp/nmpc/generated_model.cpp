#include "generated_model.hpp"

#include <algorithm>
#include <stdexcept>

#include "gtmr_nmpc_model.h"  // generated at build time

namespace gtmr::nmpc_detail {

Params model_params(const Body& body, double dt, const Vec6& d) {
  Params q;
  q[0] = body.mass;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) q[1 + 3 * i + j] = body.inertia(i, j);
  q[10] = body.g;
  q[11] = dt;
  q.segment<6>(12) = d;
  return q;
}

namespace {
using WorkFn = int (*)(casadi_int*, casadi_int*, casadi_int*, casadi_int*);
void grow(WorkFn f, casadi_int& a, casadi_int& r, casadi_int& i, casadi_int& w) {
  casadi_int a1, r1, i1, w1;
  if (f(&a1, &r1, &i1, &w1) != 0) throw std::runtime_error("generated model: work size query failed");
  a = std::max(a, a1);
  r = std::max(r, r1);
  i = std::max(i, i1);
  w = std::max(w, w1);
}
}  // namespace

GeneratedModel::GeneratedModel() {
  casadi_int a = 0, r = 0, i = 0, w = 0;
  grow(gtmr_nmpc_ode_work, a, r, i, w);
  grow(gtmr_nmpc_rk4_work, a, r, i, w);
  grow(gtmr_nmpc_rk4_sens_work, a, r, i, w);
  grow(gtmr_nmpc_euler_rates_work, a, r, i, w);
  iw_.resize(static_cast<std::size_t>(std::max<casadi_int>(i, 1)));
  w_.resize(static_cast<std::size_t>(std::max<casadi_int>(w, 1)));
  arg_.resize(static_cast<std::size_t>(std::max<casadi_int>(a, 3)));
  res_.resize(static_cast<std::size_t>(std::max<casadi_int>(r, 3)));
}

void GeneratedModel::rk4(const double* x, const double* w, const Params& q, double* x_next, double* A, double* Bw) {
  arg_[0] = x;
  arg_[1] = w;
  arg_[2] = q.data();
  res_[0] = x_next;
  int rc;
  if (A != nullptr || Bw != nullptr) {
    res_[1] = A;
    res_[2] = Bw;
    rc = gtmr_nmpc_rk4_sens(arg_.data(), res_.data(), iw_.data(), w_.data(), 0);
  } else {
    rc = gtmr_nmpc_rk4(arg_.data(), res_.data(), iw_.data(), w_.data(), 0);
  }
  if (rc != 0) throw std::runtime_error("generated model: RK4 evaluation failed");
}

void GeneratedModel::ode(const double* x, const double* w, const Params& q, double* xdot) {
  arg_[0] = x;
  arg_[1] = w;
  arg_[2] = q.data();
  res_[0] = xdot;
  if (gtmr_nmpc_ode(arg_.data(), res_.data(), iw_.data(), w_.data(), 0) != 0)
    throw std::runtime_error("generated model: ODE evaluation failed");
}

void GeneratedModel::euler_rates(const double* x, double* eta_dot, double* E) {
  arg_[0] = x;
  res_[0] = eta_dot;
  res_[1] = E;
  if (gtmr_nmpc_euler_rates(arg_.data(), res_.data(), iw_.data(), w_.data(), 0) != 0)
    throw std::runtime_error("generated model: Euler-rate evaluation failed");
}

}  // namespace gtmr::nmpc_detail
