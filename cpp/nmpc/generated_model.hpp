// C++ glue around the CasADi-generated model (generate_model.py): fixed-size
// Eigen arguments, work arrays owned by the caller's object, no allocation per call.
#pragma once

#include <vector>

#include "gtmr/dynamics.hpp"

namespace gtmr::nmpc_detail {

constexpr int kParamSize = 18;  // [m, J (9, row-major), g, dt, f_ext (3), tau_ext (3)]
using Params = Eigen::Matrix<double, kParamSize, 1>;

Params model_params(const Body& body, double dt, const Vec6& disturbance = Vec6::Zero());

// One instance per thread: the work arrays are not shared.
class GeneratedModel {
 public:
  GeneratedModel();
  // x+ and, when A and Bw are not null, A = dx+/dx (12x12), Bw = dx+/dw (12x6), column-major.
  void rk4(const double* x, const double* w, const Params& q, double* x_next, double* A = nullptr,
           double* Bw = nullptr);
  void ode(const double* x, const double* w, const Params& q, double* xdot);
  // eta_dot = W(eta)^-1 omega and E = d eta_dot / dx (3x12, column-major).
  void euler_rates(const double* x, double* eta_dot, double* E);

 private:
  std::vector<long long> iw_;
  std::vector<double> w_;
  std::vector<const double*> arg_;
  std::vector<double*> res_;
};

}  // namespace gtmr::nmpc_detail
