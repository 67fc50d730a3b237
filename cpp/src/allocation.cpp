#include "gtmr/allocation.hpp"

#include <cmath>

#include <Eigen/SVD>

namespace gtmr {

Mat3X force_matrix(const Platform& p) {
  const Mat3X Z = unit_axes(p);
  Mat3X F(3, Z.cols());
  for (Eigen::Index i = 0; i < Z.cols(); ++i) F.col(i) = p.rotors[static_cast<std::size_t>(i)].c_f * Z.col(i);
  return F;
}

Mat3X moment_matrix(const Platform& p) {
  const Mat3X Z = unit_axes(p);
  Mat3X M(3, Z.cols());
  for (Eigen::Index i = 0; i < Z.cols(); ++i) {
    const Rotor& r = p.rotors[static_cast<std::size_t>(i)];
    const Vec3 z = Z.col(i);
    M.col(i) = r.c_f * r.position.cross(z) + r.spin * r.kappa * z;
  }
  return M;
}

Mat6X wrench_matrix(const Platform& p) {
  Mat6X W(6, static_cast<Eigen::Index>(p.rotors.size()));
  W.topRows<3>() = force_matrix(p);
  W.bottomRows<3>() = moment_matrix(p);
  return W;
}

namespace {

// Full SVD (V square) so that the kernel basis is available.
struct Svd {
  Eigen::JacobiSVD<MatX> svd;
  int rank;
  Svd(const MatX& A, double rel_tol) : svd(A, Eigen::ComputeFullV), rank(0) {
    const VecX& s = svd.singularValues();
    if (s.size() > 0 && s[0] > 0.0)
      for (Eigen::Index i = 0; i < s.size(); ++i)
        if (s[i] > rel_tol * s[0]) ++rank;
  }
};

}  // namespace

int numerical_rank(const MatX& A, double rel_tol) {
  if (A.size() == 0) return 0;
  Eigen::JacobiSVD<MatX> svd(A);
  const VecX& s = svd.singularValues();
  int rank = 0;
  if (s.size() > 0 && s[0] > 0.0)
    for (Eigen::Index i = 0; i < s.size(); ++i)
      if (s[i] > rel_tol * s[0]) ++rank;
  return rank;
}

MatX kernel_basis(const MatX& A, double rel_tol) {
  if (A.rows() == 0) return MatX::Identity(A.cols(), A.cols());
  const Svd s(A, rel_tol);
  return s.svd.matrixV().rightCols(A.cols() - s.rank);
}

MatX row_space_basis(const MatX& A, double rel_tol) {
  if (A.rows() == 0) return MatX(A.cols(), 0);
  const Svd s(A, rel_tol);
  return s.svd.matrixV().leftCols(s.rank);
}

MatX echelon_kernel_basis(const MatX& A, double rel_tol) {
  MatX R = kernel_basis(A, rel_tol).transpose();  // k x n, rows span Ker A
  const Eigen::Index k = R.rows(), n = R.cols();
  Eigen::Index row = 0;
  for (Eigen::Index col = 0; col < n && row < k; ++col) {
    Eigen::Index piv;
    const double best = R.col(col).segment(row, k - row).cwiseAbs().maxCoeff(&piv);
    if (best <= rel_tol) continue;  // rows are orthonormal: entries are O(1)
    piv += row;
    R.row(row).swap(R.row(piv));
    R.row(row) /= R(row, col);
    for (Eigen::Index i = 0; i < k; ++i)
      if (i != row) R.row(i) -= R(i, col) * R.row(row);
    R(row, col) = 1.0;
    ++row;
  }
  return R.transpose();
}

Allocation allocation(const Platform& p) {
  validate(p);
  Allocation a;
  a.F = force_matrix(p);
  a.M = moment_matrix(p);
  a.W.resize(6, a.F.cols());
  a.W << a.F, a.M;
  a.rank_F = numerical_rank(a.F);
  a.rank_W = numerical_rank(a.W);
  a.fully_actuated = a.rank_W == 6;
  const Svd s(a.M, kRankTolerance);
  a.rank_M = s.rank;
  a.A = s.svd.matrixV().leftCols(s.rank);
  a.B = s.svd.matrixV().rightCols(a.M.cols() - s.rank);
  a.T = s.svd.matrixV();
  return a;
}

}  // namespace gtmr
