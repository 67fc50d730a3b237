#include "gtmr/allocation.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/SVD>

#include "detail/invalid_argument.hpp"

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

using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;

// Work buffers of row_space_of and orthogonal_completion, one set per thread: the same
// types and operations as temporaries (so the same rounding), allocating only when a size
// changes.
struct RowSpaceWork {
  Eigen::HouseholderQR<MatX> qr;
  MatX leading;                                                       // the leading columns of Q
  MatX V;                                                             // right singular vectors
  Eigen::Matrix<double, 1, Eigen::Dynamic, Eigen::RowMajor> reflect;  // Householder workspace
};
RowSpaceWork& row_space_work() {
  thread_local RowSpaceWork w;
  return w;
}

// row_space into rs; with `vectors` false only the singular values and the rank (the same:
// the Jacobi sweeps do not depend on whether the rotations are accumulated). The work
// matrices stay dynamic: fixed-size ones factor with another rounding, and exact programs
// on boundary data (the allocator's u = u_max) depend on it. A must not be part of rs.
void row_space_of(const MatX& A, double rel_tol, double scale, bool vectors, RowSpace& rs) {
  if (A.rows() > 6) throw std::invalid_argument("row_space: " + std::to_string(A.rows()) + " rows; expected at most 6");
  RowSpaceWork& w = row_space_work();
  const Eigen::Index k = A.rows(), n = A.cols();
  rs.singular_values.setZero(k);
  rs.U.setIdentity(k, k);
  rs.basis.resize(0, n);
  rs.from_rows.resize(0, k);
  rs.rank = 0;
  if (k == 0 || n == 0) return;
  const unsigned options = vectors ? Eigen::ComputeFullU | Eigen::ComputeFullV : 0u;
  // A QR factorisation reduces A to a small square factor R with the same
  // singular values; the SVD of R is a fixed-size (at most 6 x 6) Jacobi SVD.
  if (n >= k) {
    w.qr.compute(A.transpose());  // A^T = Q R, R k x k
    const Small Rt = w.qr.matrixQR().topRows(k).transpose().template triangularView<Eigen::Lower>();
    const Eigen::JacobiSVD<Small> svd(Rt, options);  // R^T = Us S Vs^T
    rs.singular_values = svd.singularValues();
    if (vectors) {
      rs.U = svd.matrixU();
      w.leading.setIdentity(n, k);  // Q times the identity's leading columns, as householderQ() * I
      w.qr.householderQ().applyThisOnTheLeft(w.leading, w.reflect, n == k);
      w.V = w.leading * svd.matrixV();
    }
  } else {
    w.qr.compute(A);  // A = Q R, R n x n
    const Small R = w.qr.matrixQR().topRows(n).template triangularView<Eigen::Upper>();
    const Eigen::JacobiSVD<Small> svd(R, options);
    rs.singular_values.head(n) = svd.singularValues();
    if (vectors) {
      w.leading.setIdentity(k, k);
      w.leading.topLeftCorner(n, n) = svd.matrixU();
      w.qr.householderQ().applyThisOnTheLeft(w.leading, w.reflect, false);  // as householderQ() * blocks
      rs.U = w.leading;
      w.V = svd.matrixV();
    }
  }
  const double smax = std::max(rs.singular_values[0], scale);
  int r = 0;
  if (smax > 0.0)
    for (Eigen::Index i = 0; i < rs.singular_values.size(); ++i)
      if (rs.singular_values[i] > rel_tol * smax) ++r;
  rs.rank = r;
  if (!vectors) return;
  rs.basis = w.V.leftCols(r).transpose();
  // basis = S_r^-1 U_r^T A
  rs.from_rows = rs.singular_values.head(r).cwiseInverse().asDiagonal() * rs.U.leftCols(r).transpose();
}

}  // namespace

// The last row spaces computed on this thread. One analysis asks for the same one several
// times (the moment matrix for Z0, for the margin's slice and for its subspaces); a hit
// returns the stored result, bit for bit what computing it again gives. A miss computes
// into the oldest entry, whose buffers it takes over.
class RowSpaceMemo {
 public:
  const RowSpace& get(const MatX& A, double rel_tol, double scale) {
    for (int k = 0; k < used_; ++k) {
      const Entry& e = entries_[static_cast<std::size_t>(k)];
      if (e.complete && e.rel_tol == rel_tol && e.scale == scale && e.A.rows() == A.rows() && e.A.cols() == A.cols() &&
          std::memcmp(e.A.data(), A.data(), sizeof(double) * static_cast<std::size_t>(A.size())) == 0)
        return e.rs;
    }
    Entry& e = entries_[static_cast<std::size_t>(next_)];
    e.complete = false;  // until row_space_of returns (it may throw)
    e.A = A;             // A may be part of e.rs: factor the copy
    row_space_of(e.A, rel_tol, scale, true, e.rs);
    e.complete = true;
    e.rel_tol = rel_tol;
    e.scale = scale;
    next_ = (next_ + 1) % kSize;
    used_ = std::min(used_ + 1, kSize);
    return e.rs;
  }

 private:
  static constexpr int kSize = 4;
  struct Entry {
    MatX A;
    double rel_tol = 0.0, scale = 0.0;
    bool complete = false;
    RowSpace rs;
  };
  std::array<Entry, kSize> entries_;
  int next_ = 0, used_ = 0;
};

const RowSpace& detail::row_space_view(const MatX& A, double rel_tol, double scale) {
  thread_local RowSpaceMemo memo;
  return memo.get(A, rel_tol, scale);
}

RowSpace row_space(const MatX& A, double rel_tol, double scale) { return detail::row_space_view(A, rel_tol, scale); }

namespace {

// Orthonormal bases of Im A^T (first rank columns of Q) and Ker A (the rest): a
// Householder completion of the row-space basis.
void orthogonal_completion(const MatX& rows, Eigen::Index n, MatX& Q) {
  Q.setIdentity(n, n);
  if (rows.rows() == 0) return;
  RowSpaceWork& w = row_space_work();
  w.qr.compute(rows.transpose());
  w.qr.householderQ().applyThisOnTheLeft(Q, w.reflect, true);  // as householderQ() * Identity(n, n)
  // Keep the first columns an exact copy of the basis (householderQ may flip signs).
  Q.leftCols(rows.rows()) = rows.transpose();
}

int wide_rank(const MatX& A, double rel_tol, double scale = 0.0) {
  Eigen::JacobiSVD<MatX> svd(A);
  const VecX& s = svd.singularValues();
  const double smax = s.size() > 0 ? std::max(s[0], scale) : 0.0;
  int rank = 0;
  if (smax > 0.0)
    for (Eigen::Index i = 0; i < s.size(); ++i)
      if (s[i] > rel_tol * smax) ++rank;
  return rank;
}

}  // namespace

int numerical_rank(const MatX& A, double rel_tol, double scale) {
  if (A.size() == 0) return 0;
  if (A.rows() > 6 && A.cols() > 6) return wide_rank(A, rel_tol, scale);
  thread_local RowSpace rs;  // its buffers, kept for the next call
  if (A.rows() <= 6)
    row_space_of(A, rel_tol, scale, false, rs);
  else
    row_space_of(A.transpose(), rel_tol, scale, false, rs);
  return rs.rank;
}

bool numerically_nonzero(const MatX& A, double rel_tol, double scale) {
  // The rank is positive iff the largest singular value s exceeds rel_tol max(s, scale),
  // i.e. s > 0 and s > rel_tol scale. The margins cover the rounding of s.
  const double fro = A.norm(), limit = rel_tol * scale;
  if (!(fro > 0.0)) return false;
  const double k = std::sqrt(static_cast<double>(std::min(A.rows(), A.cols())));
  if (fro > k * limit * (1.0 + 1e-12)) return true;
  if (fro * (1.0 + 1e-12) <= limit) return false;
  return numerical_rank(A, rel_tol, scale) > 0;
}

MatX kernel_of(const RowSpace& rs) {
  const Eigen::Index n = rs.basis.cols();
  thread_local MatX Q;
  orthogonal_completion(rs.basis, n, Q);
  return Q.rightCols(n - rs.rank);
}

MatX kernel_basis(const MatX& A, double rel_tol, double scale) {
  if (A.rows() == 0) return MatX::Identity(A.cols(), A.cols());
  if (A.rows() <= 6) return kernel_of(detail::row_space_view(A, rel_tol, scale));
  const Eigen::JacobiSVD<MatX> svd(A, Eigen::ComputeFullV);
  return svd.matrixV().rightCols(A.cols() - wide_rank(A, rel_tol, scale));
}

MatX row_space_basis(const MatX& A, double rel_tol, double scale) {
  if (A.rows() == 0) return MatX(A.cols(), 0);
  if (A.rows() <= 6) return detail::row_space_view(A, rel_tol, scale).basis.transpose();
  const Eigen::JacobiSVD<MatX> svd(A, Eigen::ComputeFullV);
  return svd.matrixV().leftCols(wide_rank(A, rel_tol, scale));
}

MatX echelon_kernel_basis(const MatX& A, double rel_tol, double scale) {
  MatX R = kernel_basis(A, rel_tol, scale).transpose();  // k x n, rows span Ker A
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

detail::Ranks detail::ranks(const Mat3X& F, const Mat3X& M, const VecX& working) {
  const VecX keep = (working.array() != 0.0).cast<double>();
  Mat6X W(6, F.cols());
  W << F * keep.asDiagonal(), M * keep.asDiagonal();
  return {numerical_rank(W.topRows<3>(), kRankTolerance, 1.0), numerical_rank(W.bottomRows<3>(), kRankTolerance, 1.0),
          numerical_rank(W, kRankTolerance, 1.0)};
}

detail::Normalized detail::normalize(const Platform& p, const std::vector<int>& failed) {
  validate(p);
  return normalize_validated(p, failed);
}

detail::Normalized detail::normalize_validated(const Platform& p, const std::vector<int>& failed) {
  Normalized out;
  out.scales = platform_scales(p);
  const Platform q = normalized(p, out.scales);
  const int n = static_cast<int>(q.rotors.size());
  out.F = force_matrix(q);
  out.M = moment_matrix(q);
  out.u_max.resize(n);
  for (int i = 0; i < n; ++i) out.u_max[i] = q.rotors[static_cast<std::size_t>(i)].u_max;
  for (int i : failed) {
    if (i < 0 || i >= n)
      detail::invalid("failed rotor " + std::to_string(i), "a rotor index in 0.." + std::to_string(n - 1));
    out.u_max[i] = 0.0;
  }
  out.hover_force = q.mass * q.g;
  return out;
}

Allocation allocation(const Platform& p) {
  validate(p);
  Allocation a;
  a.F = force_matrix(p);
  a.M = moment_matrix(p);
  a.W.resize(6, a.F.cols());
  a.W << a.F, a.M;
  // Decisions in the platform's units (docs/model.md section 8.2).
  const detail::Normalized q = detail::normalize_validated(p);
  const Mat3X& Mq = q.M;
  const detail::Ranks r = detail::ranks(q.F, q.M, q.u_max);
  a.rank_F = r.F;
  a.rank_W = r.W;
  a.fully_actuated = a.rank_W == 6;
  const RowSpace& rs = detail::row_space_view(Mq, kRankTolerance, 1.0);
  a.rank_M = rs.rank;
  orthogonal_completion(rs.basis, a.M.cols(), a.T);
  a.A = a.T.leftCols(rs.rank);
  a.B = a.T.rightCols(a.M.cols() - rs.rank);
  return a;
}

}  // namespace gtmr
