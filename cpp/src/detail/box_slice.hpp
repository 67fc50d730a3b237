// Internal: the basic solutions of { u : lo <= u <= hi, M u = 0 }, basis by
// basis. Shared by the zero-moment polytope (vertices) and the hover margin
// (vertices as affine functions of a shrinking of the bounds).
//
// M has at most 3 rows (a moment matrix), so a basis has at most 3 inputs and
// all per-basis matrices have small fixed maximum sizes: no heap allocation in
// the enumeration loops.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Dense>
#include <Eigen/SVD>

#include "detail/subsets.hpp"
#include "gtmr/allocation.hpp"
#include "gtmr/interrupt.hpp"
#include "gtmr/platform.hpp"
#include "gtmr/types.hpp"

namespace gtmr::detail {

// Enumeration cost grows as C(free, rank) 2^(free - rank); more free inputs than an
// analysis accepts (platform.hpp, kMaxAnalysisRotors) are refused.
constexpr int kMaxFree = kMaxAnalysisRotors;

using RowBlock = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, kMaxFree>;  // r x m
using SmallSquare = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;
using SmallVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 3, 1>;
using FreeVec = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxFree, 1>;

// The constraints restricted to the free inputs (lo < hi): N x = c with
// orthonormal rows (N = V_r^T of the SVD), r = rank. M is that of a normalized
// platform (allocation.hpp): the rank counts singular values above kRankTolerance.
struct SliceSystem {
  std::vector<int> free;  // input indices with lo < hi
  int rank = 0;
  bool empty = false;  // the fixed inputs alone violate M u = 0
  RowBlock N;
  SmallVec c;
  SmallVec sigma;  // the singular values of the free constraints behind N (rank of them)
};

inline SliceSystem slice_system(const MatX& M, const VecX& lo, const VecX& hi) {
  if (M.rows() > 3) throw std::invalid_argument("slice_system: expected at most 3 constraint rows");
  SliceSystem s;
  const int n = static_cast<int>(M.cols());
  s.free.reserve(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i)
    if (hi[i] > lo[i]) s.free.push_back(i);
  const int nf = static_cast<int>(s.free.size());
  // Work buffers kept by the thread (allocating only when a size changes); the same
  // operations as temporaries, so the same rounding.
  thread_local MatX Mf;
  thread_local VecX fixed, rhs, resid;
  Mf.resize(M.rows(), nf);
  for (int j = 0; j < nf; ++j) Mf.col(j) = M.col(s.free[static_cast<std::size_t>(j)]);
  fixed = lo;
  for (int i : s.free) fixed[i] = 0.0;
  rhs.noalias() = M * fixed;
  rhs = -rhs;  // -(M fixed)
  const double scale = std::max(1.0, M.cwiseAbs().maxCoeff() * hi.cwiseAbs().maxCoeff());
  if (nf > kMaxFree) check_analysis_rotors(nf, "zero-moment enumeration");
  if (nf == 0 || M.rows() == 0) {
    s.N.resize(0, nf);
    s.c.resize(0);
    s.empty = rhs.size() > 0 && rhs.cwiseAbs().maxCoeff() > 1e-12 * scale;
    return s;
  }
  const RowSpace& rs = row_space_view(Mf, kRankTolerance, 1.0);  // normalized platforms: reference scale 1
  s.rank = rs.rank;
  // Constraints outside the row space must hold by themselves.
  resid.noalias() = rs.U.rightCols(M.rows() - s.rank).transpose() * rhs;
  s.empty = resid.size() > 0 && resid.cwiseAbs().maxCoeff() > 1e-12 * scale;
  s.N = rs.basis;
  s.c = rs.from_rows * rhs;
  s.sigma = rs.singular_values.head(s.rank);
  return s;
}

// The slice system of { 0 <= u <= bounds, M u = 0 } where bounds is u_max with more inputs
// at 0 (failed), from full = slice_system(M, 0, u_max): the free constraints are
// U diag(sigma) N in full, so those of the remaining inputs W are U diag(sigma) N_W and the
// failure needs only a QR of N_W^T diag(sigma) (|W| x 3) and a 3 x 3 SVD, not M factored
// again (docs/model.md 5). The rank counts singular values as slice_system does; a full
// system of rank below 3 or fewer than 3 remaining inputs factor the failure's own columns.
inline SliceSystem failure_slice_system(const MatX& M, const VecX& bounds, const SliceSystem& full) {
  using Tall = Eigen::Matrix<double, Eigen::Dynamic, 3, 0, kMaxFree, 3>;
  SliceSystem s;
  std::array<int, kMaxFree> position{};  // of each remaining input in full.free
  s.free.reserve(full.free.size());
  for (std::size_t j = 0; j < full.free.size(); ++j)
    if (bounds[full.free[j]] > 0.0) {
      position[s.free.size()] = static_cast<int>(j);
      s.free.push_back(full.free[j]);
    }
  const int nw = static_cast<int>(s.free.size());
  if (full.empty || full.rank != 3 || full.c.cwiseAbs().maxCoeff() != 0.0 || nw < 3)
    return slice_system(M, VecX::Zero(bounds.size()), bounds);
  Tall A(nw, 3);
  for (int j = 0; j < nw; ++j)
    for (int i = 0; i < 3; ++i) A(j, i) = full.N(i, position[static_cast<std::size_t>(j)]) * full.sigma[i];
  const Eigen::HouseholderQR<Tall> qr(A);  // A = Q R: the constraints are R^T Q^T
  const Mat3 Rt = qr.matrixQR().topRows<3>().triangularView<Eigen::Upper>().toDenseMatrix().transpose();
  const Eigen::JacobiSVD<Mat3> svd(Rt, Eigen::ComputeFullV);  // R^T = Us S Vs^T
  const Vec3 sv = svd.singularValues();
  const double smax = std::max(sv[0], 1.0);  // reference scale 1, as in slice_system
  for (int i = 0; i < 3; ++i)
    if (sv[i] > kRankTolerance * smax) ++s.rank;
  // Rows of Vs^T Q^T: orthonormal, spanning the constraints' row space.
  const Tall Q = qr.householderQ() * Tall::Identity(nw, 3);
  s.N = (Q * svd.matrixV().leftCols(s.rank)).transpose();
  s.c = SmallVec::Zero(s.rank);
  s.sigma = sv.head(s.rank);
  return s;
}

// Whether some free input is constant on a slice of rank 3: its row of the kernel of
// the free constraints, -N_B^-1 N_N in the basic/nonbasic split, is zero (every entry
// below `tol`; nonbasic inputs have unit rows). Decided in the best-conditioned basis:
// N has orthonormal rows, so by Cauchy-Binet the largest |det N_B| is at least
// 1/sqrt(C(free, 3)) and N_B^-1 adds little rounding.
inline bool has_constant_input(const SliceSystem& s, double tol) {
  if (s.empty || s.rank != 3) return false;
  const int nf = static_cast<int>(s.free.size());
  double best = 0.0;
  std::array<int, 3> basis{};
  for_each_subset(nf, 3, [&](const std::vector<int>& b) {
    Mat3 NB;
    for (int j = 0; j < 3; ++j) NB.col(j) = s.N.col(b[static_cast<std::size_t>(j)]);
    const double det = std::abs(NB.determinant());
    if (det > best) best = det, basis = {b[0], b[1], b[2]};
  });
  if (!(best > 1e-9)) return false;
  Mat3 NB;
  for (int j = 0; j < 3; ++j) NB.col(j) = s.N.col(basis[static_cast<std::size_t>(j)]);
  const Mat3 inv = NB.inverse();
  Vec3 row_max = Vec3::Zero();  // per basic input, the largest |entry| of its kernel row
  for (int j = 0; j < nf; ++j)
    if (j != basis[0] && j != basis[1] && j != basis[2]) {
      const Vec3 k = inv * Vec3(s.N.col(j));
      row_max = row_max.cwiseMax(k.cwiseAbs());
    }
  return row_max.minCoeff() <= tol;
}

// One basis: x_B = x0 - K x_N in the free-input coordinates (basic and
// nonbasic hold positions in SliceSystem::free).
struct SliceBasis {
  int r = 0, m = 0;
  std::array<int, 3> basic{};
  std::array<int, kMaxFree> nonbasic{};
  RowBlock K;
  SmallVec x0;
};

// Calls visit(basis) for every nonsingular basis of the system, the bases in the
// lexicographic order of their basic inputs. A visit returning bool ends the
// enumeration by returning false.
template <class Visit>
void for_each_basis(const SliceSystem& s, Visit&& visit) {
  if (s.empty) return;
  const int nf = static_cast<int>(s.free.size()), r = s.rank, m = nf - r;
  SliceBasis b;
  b.r = r;
  b.m = m;
  SmallSquare NB(r, r);
  RowBlock NN(r, m);
  Eigen::PartialPivLU<SmallSquare> lu(r);
  constexpr bool kCanStop = std::is_same_v<std::invoke_result_t<Visit&, const SliceBasis&>, bool>;
  for_each_subset(nf, r, [&](const std::vector<int>& basic) -> bool {
    poll_interrupt(static_cast<std::size_t>(nf));  // the work of setting up a basis
    std::array<char, kMaxFree> is_basic{};
    for (int j = 0; j < r; ++j) {
      b.basic[static_cast<std::size_t>(j)] = basic[static_cast<std::size_t>(j)];
      NB.col(j) = s.N.col(basic[static_cast<std::size_t>(j)]);
      is_basic[static_cast<std::size_t>(basic[static_cast<std::size_t>(j)])] = 1;
    }
    for (int j = 0, k = 0; j < nf; ++j)
      if (!is_basic[static_cast<std::size_t>(j)]) b.nonbasic[static_cast<std::size_t>(k++)] = j;
    // Rows of N are orthonormal, so |det N_B| <= 1 and regular bases are O(1).
    bool regular = true;
    if (r == 3) {
      const Mat3 B3 = NB;
      const double det = B3.determinant();
      regular = std::abs(det) > 1e-9;
      if (regular) {
        // Fixed-size 3x3 products column by column (a dynamic product has a large setup cost).
        const Mat3 inv = B3.inverse();
        b.K.resize(3, m);
        for (int j = 0; j < m; ++j) {
          const Vec3 col = s.N.col(b.nonbasic[static_cast<std::size_t>(j)]);
          b.K.col(j) = inv * col;
        }
        const Vec3 c3 = s.c;
        b.x0 = inv * c3;
      }
    } else if (r > 0) {
      lu.compute(NB);
      regular = std::abs(lu.determinant()) > 1e-9;
      if (regular) {
        for (int j = 0; j < m; ++j) NN.col(j) = s.N.col(b.nonbasic[static_cast<std::size_t>(j)]);
        b.K = lu.solve(NN);
        b.x0 = lu.solve(s.c);
      }
    } else {
      b.K.resize(0, m);
      b.x0.resize(0);
    }
    if (!regular) return true;
    if constexpr (kCanStop) {
      return visit(static_cast<const SliceBasis&>(b));
    } else {
      visit(static_cast<const SliceBasis&>(b));
      return true;
    }
  });
}

// The vertices of the slice `sys` of the box [lo, hi]: visit(u) for each, in u (size n,
// the fixed inputs at lo).
template <class Visit>
void slice_vertices(const SliceSystem& sys, const VecX& lo, const VecX& hi, VecX& u, Visit&& visit) {
  double width = 0.0;
  for (int i : sys.free) width = std::max(width, hi[i] - lo[i]);
  const double tol = 1e-12 * width;
  u = lo;
  for_each_basis(sys, [&](const SliceBasis& b) {
    const int r = b.r, m = b.m;
    // Plain arrays in the loop over bound patterns: it runs 2^m times per basis.
    int bi[3], ni[kMaxFree];
    double blo[3], bhi[3], uB[3], K[kMaxFree][3], uN[kMaxFree], step[kMaxFree];
    for (int j = 0; j < r; ++j) {
      bi[j] = sys.free[static_cast<std::size_t>(b.basic[static_cast<std::size_t>(j)])];
      blo[j] = lo[bi[j]] - tol;
      bhi[j] = hi[bi[j]] + tol;
      uB[j] = b.x0[j];
    }
    for (int k = 0; k < m; ++k) {
      ni[k] = sys.free[static_cast<std::size_t>(b.nonbasic[static_cast<std::size_t>(k)])];
      uN[k] = lo[ni[k]];
      step[k] = hi[ni[k]] - lo[ni[k]];
      for (int j = 0; j < r; ++j) {
        K[k][j] = b.K(j, k);
        uB[j] -= K[k][j] * uN[k];
      }
    }
    // Gray code: one nonbasic input flips between its bounds per step. The bound it
    // sits at is kept as a bit: lo + (hi - lo) - (hi - lo) need not round back to lo.
    const unsigned long count = 1ul << m;
    for (unsigned long p = 0; p < count; ++p) {
      if (gray_poll_due(p)) poll_interrupt(gray_poll_work(p, count));
      if (p > 0) {
        const GrayStep g = gray_step(p);
        const int k = g.bit;
        const double delta = g.to_upper ? step[k] : -step[k];
        uN[k] = g.to_upper ? hi[ni[k]] : lo[ni[k]];
        for (int j = 0; j < r; ++j) uB[j] -= K[k][j] * delta;
      }
      bool ok = true;
      for (int j = 0; j < r; ++j) ok = ok && uB[j] >= blo[j] && uB[j] <= bhi[j];
      if (!ok) continue;
      // Recompute the vertex directly: no drift from the incremental updates.
      for (int k = 0; k < m; ++k) u[ni[k]] = uN[k];
      for (int j = 0; j < r; ++j) {
        double x = b.x0[j];
        for (int k = 0; k < m; ++k) x -= K[k][j] * uN[k];
        u[bi[j]] = std::min(std::max(x, lo[bi[j]]), hi[bi[j]]);
      }
      visit(u);
    }
  });
}

// The vertices of { u : lo <= u <= hi, M u = 0 }: visit(u) for each (the template behind the
// public for_each_slice_vertex, for callers inside the library: no std::function per vertex).
template <class Visit>
void visit_slice_vertices(const MatX& M, const VecX& lo, const VecX& hi, Visit&& visit) {
  VecX u;
  slice_vertices(slice_system(M, lo, hi), lo, hi, u, visit);
}

}  // namespace gtmr::detail
