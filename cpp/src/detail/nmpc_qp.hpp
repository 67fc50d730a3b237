// A thin RAII wrapper of HPIPM's OCP-QP interior-point solver (the version the
// casadi wheel ships: stage-by-stage setters, d_ocp_qp_dim_set_all with one ns array).
// Matrices are Eigen column-major, as HPIPM's setters expect; Eigen::Ref binds fixed-size
// and dynamic matrices alike without a copy.
#pragma once

#include <memory>
#include <vector>

#include "gtmr/types.hpp"

namespace gtmr::nmpc_detail {

struct QpDims {
  int N = 0;                                  // stages 0..N
  std::vector<int> nx, nu, nbx, nbu, ng, ns;  // N+1 each
  std::vector<int> nbxe;  // state bounds that are equalities (the first nbxe[k] of them); empty = none
};

struct QpSettings {
  int mode = 0;  // hpipm_mode: 0 SPEED_ABS, 1 SPEED, 2 BALANCE, 3 ROBUST
  int iter_max = 50;
  double tol = 1e-8;
  bool warm_start = true;  // start from the previous primal-dual solution
};

struct QpOutcome {
  int status = 0;
  int iterations = 0;
  double residual = 0.0;  // max of the stationarity, equality, inequality and complementarity residuals
};

class OcpQp {
 public:
  OcpQp(const QpDims& dims, const QpSettings& settings);
  ~OcpQp();
  OcpQp(const OcpQp&) = delete;
  OcpQp& operator=(const OcpQp&) = delete;

  const QpDims& dims() const { return dims_; }

  // Dynamics x_{k+1} = A_k x_k + B_k u_k + b_k, k = 0..N-1.
  using MatRef = Eigen::Ref<const MatX>;
  using VecRef = Eigen::Ref<const VecX>;

  void set_A(int k, MatRef A);
  void set_B(int k, MatRef B);
  void set_b(int k, VecRef b);
  // Cost 1/2 [u; x]^T [R S; S^T Q] [u; x] + r^T u + q^T x, stage k.
  void set_Q(int k, MatRef Q);
  void set_R(int k, MatRef R);
  void set_q(int k, VecRef q);
  void set_r(int k, VecRef r);
  // Box constraints on u_k and x_k (indices into u_k / x_k).
  void set_idxbu(int k, const std::vector<int>& idx);
  void set_bu(int k, VecRef lower, VecRef upper);
  // The first nbxe[k] state bounds are equalities (lower = upper).
  void set_idxbx(int k, const std::vector<int>& idx);
  void set_bx(int k, VecRef lower, VecRef upper);
  // General constraints lg <= C x_k + D u_k <= ug.
  void set_C(int k, MatRef C);
  void set_D(int k, MatRef D);
  void set_g(int k, VecRef lower, VecRef upper);
  // Slacks: idx into [box constraints, general constraints] of stage k; penalty
  // z^T s + 1/2 s^T diag(Z) s on both the lower and the upper slacks, s >= 0.
  void set_soft(int k, const std::vector<int>& idx, double Z, double z);

  // Forget the previous solution (the next solve starts cold).
  void reset_solution();

  QpOutcome solve();
  void get_u(int k, double* u) const;
  void get_x(int k, double* x) const;

 private:
  struct Impl;
  QpDims dims_;
  QpSettings settings_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace gtmr::nmpc_detail
