#include "gtmr/allocation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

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

RowSpace row_space(const MatX& A, double rel_tol) {
  const Eigen::Index k = A.rows(), n = A.cols();
  if (k > 6) throw std::invalid_argument("row_space: " + std::to_string(k) + " rows; expected at most 6");
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
  using Rows = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor, 6, Eigen::Dynamic>;
  RowSpace rs;
  rs.singular_values = VecX::Zero(k);
  rs.U = MatX::Identity(k, k);
  if (k == 0 || n == 0) {
    rs.basis.resize(0, n);
    rs.from_rows.resize(0, k);
    return rs;
  }
  const Small G = A * A.transpose();
  const Eigen::SelfAdjointEigenSolver<Small> eig(G);
  Small Ut = eig.eigenvectors().transpose();  // rows: eigenvectors, ascending eigenvalues
  Rows B = Ut * A;                            // orthogonal rows, norms = singular values
  // Order by the row norms, descending.
  std::array<Eigen::Index, 6> order{};
  std::array<double, 6> norms{};
  for (Eigen::Index i = 0; i < k; ++i) {
    order[static_cast<std::size_t>(i)] = i;
    norms[static_cast<std::size_t>(i)] = B.row(i).norm();
  }
  for (Eigen::Index i = 1; i < k; ++i)  // insertion sort of at most 6 entries
    for (Eigen::Index j = i; j > 0 && norms[static_cast<std::size_t>(order[static_cast<std::size_t>(j)])] >
                                          norms[static_cast<std::size_t>(order[static_cast<std::size_t>(j - 1)])]; --j)
      std::swap(order[static_cast<std::size_t>(j)], order[static_cast<std::size_t>(j - 1)]);
  for (Eigen::Index i = 0; i < k; ++i) {
    const Eigen::Index o = order[static_cast<std::size_t>(i)];
    rs.singular_values[i] = norms[static_cast<std::size_t>(o)];
    rs.U.col(i) = Ut.row(o).transpose();
  }
  const double smax = rs.singular_values[0];
  int r = 0;
  if (smax > 0.0)
    for (Eigen::Index i = 0; i < k; ++i)
      if (rs.singular_values[i] > rel_tol * smax) ++r;
  rs.rank = r;
  // Orthonormalise the leading rows of U^T A (modified Gram-Schmidt, twice),
  // carrying the same row operations on U^T so that basis = from_rows A.
  Rows Q(r, n);
  Small L(r, k);
  for (int i = 0; i < r; ++i) {
    const Eigen::Index o = order[static_cast<std::size_t>(i)];
    Q.row(i) = B.row(o);
    L.row(i) = Ut.row(o);
  }
  for (int pass = 0; pass < 2; ++pass)
    for (int i = 0; i < r; ++i) {
      for (int j = 0; j < i; ++j) {
        const double d = Q.row(i).dot(Q.row(j));
        Q.row(i) -= d * Q.row(j);
        L.row(i) -= d * L.row(j);
      }
      const double nrm = Q.row(i).norm();
      Q.row(i) /= nrm;
      L.row(i) /= nrm;
    }
  rs.basis = Q;
  rs.from_rows = L;
  return rs;
}

namespace {

// Orthonormal bases of Im A^T (first rank columns) and Ker A (the rest): a
// Householder completion of the row-space basis.
MatX orthogonal_completion(const MatX& rows, Eigen::Index n) {
  if (rows.rows() == 0) return MatX::Identity(n, n);
  const Eigen::HouseholderQR<MatX> qr(rows.transpose());
  MatX Q = qr.householderQ() * MatX::Identity(n, n);
  // Keep the first columns an exact copy of the basis (householderQ may flip signs).
  Q.leftCols(rows.rows()) = rows.transpose();
  return Q;
}

int wide_rank(const MatX& A, double rel_tol) {
  Eigen::JacobiSVD<MatX> svd(A);
  const VecX& s = svd.singularValues();
  int rank = 0;
  if (s.size() > 0 && s[0] > 0.0)
    for (Eigen::Index i = 0; i < s.size(); ++i)
      if (s[i] > rel_tol * s[0]) ++rank;
  return rank;
}

}  // namespace

int numerical_rank(const MatX& A, double rel_tol) {
  if (A.size() == 0) return 0;
  if (A.rows() <= 6) return row_space(A, rel_tol).rank;
  if (A.cols() <= 6) return row_space(A.transpose(), rel_tol).rank;
  return wide_rank(A, rel_tol);
}

MatX kernel_basis(const MatX& A, double rel_tol) {
  if (A.rows() == 0) return MatX::Identity(A.cols(), A.cols());
  if (A.rows() <= 6) {
    const RowSpace rs = row_space(A, rel_tol);
    return orthogonal_completion(rs.basis, A.cols()).rightCols(A.cols() - rs.rank);
  }
  const Eigen::JacobiSVD<MatX> svd(A, Eigen::ComputeFullV);
  return svd.matrixV().rightCols(A.cols() - wide_rank(A, rel_tol));
}

MatX row_space_basis(const MatX& A, double rel_tol) {
  if (A.rows() == 0) return MatX(A.cols(), 0);
  if (A.rows() <= 6) return row_space(A, rel_tol).basis.transpose();
  const Eigen::JacobiSVD<MatX> svd(A, Eigen::ComputeFullV);
  return svd.matrixV().leftCols(wide_rank(A, rel_tol));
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
  const RowSpace rs = row_space(a.M);
  a.rank_M = rs.rank;
  a.T = orthogonal_completion(rs.basis, a.M.cols());
  a.A = a.T.leftCols(rs.rank);
  a.B = a.T.rightCols(a.M.cols() - rs.rank);
  return a;
}

}  // namespace gtmr
