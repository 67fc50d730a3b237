// Internal: the basic solutions of { u : lo <= u <= hi, M u = 0 }, basis by
// basis. Shared by the zero-moment polytope (vertices) and the hover margin
// (vertices as affine functions of a shrinking of the bounds).
#pragma once

#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "gtmr/allocation.hpp"
#include "gtmr/types.hpp"

namespace gtmr::detail {

// The constraints restricted to the free inputs (lo < hi): N x = c with
// orthonormal rows (N = V_r^T of the SVD), r = rank.
struct SliceSystem {
  std::vector<int> free;  // input indices with lo < hi
  int rank = 0;
  bool empty = false;     // the fixed inputs alone violate M u = 0
  MatX N;
  VecX c;
};

// Enumeration cost grows as C(free, rank) 2^(free - rank); beyond this many
// nonbasic inputs it is refused.
constexpr int kMaxNonbasic = 24;

inline SliceSystem slice_system(const MatX& M, const VecX& lo, const VecX& hi) {
  SliceSystem s;
  const int n = static_cast<int>(M.cols());
  for (int i = 0; i < n; ++i)
    if (hi[i] > lo[i]) s.free.push_back(i);
  const int nf = static_cast<int>(s.free.size());
  MatX Mf(M.rows(), nf);
  for (int j = 0; j < nf; ++j) Mf.col(j) = M.col(s.free[static_cast<std::size_t>(j)]);
  VecX fixed = lo;
  for (int i : s.free) fixed[i] = 0.0;
  const VecX rhs = -(M * fixed);
  if (nf == 0 || M.rows() == 0) {
    s.N = MatX(0, nf);
    s.c = VecX(0);
    s.empty = M.rows() > 0 && rhs.size() > 0 && rhs.cwiseAbs().maxCoeff() > 1e-12 * std::max(1.0, M.cwiseAbs().maxCoeff() * hi.cwiseAbs().maxCoeff());
    return s;
  }
  const Eigen::JacobiSVD<MatX> svd(Mf, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const VecX& sv = svd.singularValues();
  if (sv[0] > 0.0)
    for (Eigen::Index i = 0; i < sv.size(); ++i)
      if (sv[i] > kRankTolerance * sv[0]) ++s.rank;
  const VecX resid = svd.matrixU().rightCols(M.rows() - s.rank).transpose() * rhs;
  const double scale = std::max(1.0, M.cwiseAbs().maxCoeff() * hi.cwiseAbs().maxCoeff());
  s.empty = resid.size() > 0 && resid.cwiseAbs().maxCoeff() > 1e-12 * scale;
  s.N = svd.matrixV().leftCols(s.rank).transpose();
  s.c = (svd.matrixU().leftCols(s.rank).transpose() * rhs).cwiseQuotient(sv.head(s.rank));
  if (nf - s.rank > kMaxNonbasic)
    throw std::invalid_argument("zero-moment slice with " + std::to_string(nf) + " free rotors and rank " +
                                std::to_string(s.rank) + ": expected at most " + std::to_string(kMaxNonbasic) +
                                " free rotors beyond the rank");
  return s;
}

// One basis: x_B = x0 - K x_N in the free-input coordinates (basic and
// nonbasic hold positions in SliceSystem::free).
struct SliceBasis {
  std::vector<int> basic, nonbasic;
  MatX K;
  VecX x0;
};

// Calls visit(basis) for every nonsingular basis of the system.
template <class Visit>
void for_each_basis(const SliceSystem& s, Visit&& visit) {
  if (s.empty) return;
  const int nf = static_cast<int>(s.free.size()), r = s.rank, m = nf - r;
  SliceBasis b;
  b.basic.resize(static_cast<std::size_t>(r));
  b.nonbasic.resize(static_cast<std::size_t>(m));
  std::iota(b.basic.begin(), b.basic.end(), 0);
  std::vector<char> is_basic(static_cast<std::size_t>(nf));
  MatX NB(r, r), NN(r, m);
  while (true) {
    std::fill(is_basic.begin(), is_basic.end(), 0);
    for (int j = 0; j < r; ++j) {
      NB.col(j) = s.N.col(b.basic[static_cast<std::size_t>(j)]);
      is_basic[static_cast<std::size_t>(b.basic[static_cast<std::size_t>(j)])] = 1;
    }
    for (int j = 0, k = 0; j < nf; ++j)
      if (!is_basic[static_cast<std::size_t>(j)]) b.nonbasic[static_cast<std::size_t>(k++)] = j;
    bool regular = true;
    if (r > 0) {
      const Eigen::PartialPivLU<MatX> lu(NB);
      // Rows of N are orthonormal, so |det N_B| <= 1 and regular bases are O(1).
      regular = std::abs(lu.determinant()) > 1e-9;
      if (regular) {
        for (int j = 0; j < m; ++j) NN.col(j) = s.N.col(b.nonbasic[static_cast<std::size_t>(j)]);
        b.K = lu.solve(NN);
        b.x0 = lu.solve(s.c);
      }
    } else {
      b.K = MatX(0, m);
      b.x0 = VecX(0);
    }
    if (regular) visit(static_cast<const SliceBasis&>(b));
    // Next r-subset in lexicographic order.
    int i = r - 1;
    while (i >= 0 && b.basic[static_cast<std::size_t>(i)] == nf - r + i) --i;
    if (i < 0) return;
    ++b.basic[static_cast<std::size_t>(i)];
    for (int j = i + 1; j < r; ++j) b.basic[static_cast<std::size_t>(j)] = b.basic[static_cast<std::size_t>(j - 1)] + 1;
  }
}

}  // namespace gtmr::detail
