// Allocation matrices F, M, W = [F; M], ranks, and the force-moment decoupling
// T = [A | B] of docs/model.md section 2 (thesis (2.23)-(2.51)).
#pragma once

#include <vector>

#include "gtmr/platform.hpp"
#include "gtmr/types.hpp"

namespace gtmr {

// Rank tolerance: a singular value counts when it exceeds kRankTolerance times the
// larger of the matrix's largest singular value and a reference `scale`. It absorbs
// the rounding of cos(pi/2) ~ 6e-17 and similar. The analyses pass scale = 1 on
// normalized platforms (platform.hpp), so that a matrix of rounding noise (M of
// radial axes through the rotor positions) has rank 0, not 3 (docs/model.md 8.2).
constexpr double kRankTolerance = 1e-10;

// Column i: c_f,i z_i (2.23).
Mat3X force_matrix(const Platform& platform);
// Column i: c_f,i p_i x z_i + s_i kappa_i z_i (2.26)-(2.27).
Mat3X moment_matrix(const Platform& platform);
// W = [F; M] (2.30).
Mat6X wrench_matrix(const Platform& platform);

int numerical_rank(const MatX& A, double rel_tol = kRankTolerance, double scale = 0.0);
// numerical_rank(A, rel_tol, scale) > 0, mostly without the SVD: the largest singular
// value lies between |A|_F / sqrt(min(rows, cols)) and |A|_F (rel_tol < 1).
bool numerically_nonzero(const MatX& A, double rel_tol = kRankTolerance, double scale = 0.0);

// Rank-revealing SVD of a matrix A with at most 6 rows (F, M, W and their
// column subsets): a Householder QR reduces A to a square factor of at most
// 6 x 6, whose fixed-size Jacobi SVD gives the singular values (to eps times the
// largest, as the rank tolerance needs) at a fraction of a dynamic SVD's cost.
struct RowSpace {
  int rank = 0;
  VecX singular_values;  // descending, one per row of A (zeros beyond the columns)
  MatX U;                // rows(A) x rows(A) orthogonal, columns ordered like singular_values
  MatX basis;            // rank x n, orthonormal rows spanning Im A^T
  MatX from_rows;        // rank x rows(A): basis = from_rows A, so A x = y gives basis x = from_rows y
};
RowSpace row_space(const MatX& A, double rel_tol = kRankTolerance, double scale = 0.0);
// Orthonormal basis (columns) of the kernel of the matrix whose row space `rs` is.
MatX kernel_of(const RowSpace& rs);
// Orthonormal basis (columns) of Ker A.
MatX kernel_basis(const MatX& A, double rel_tol = kRankTolerance, double scale = 0.0);
// Orthonormal basis (columns) of Im A^T, the orthogonal complement of Ker A.
MatX row_space_basis(const MatX& A, double rel_tol = kRankTolerance, double scale = 0.0);
// The kernel basis SageMath returns: the columns of the transposed reduced row
// echelon form of any kernel basis, so that the first rows are the identity in
// the generic case (thesis (3.6)).
MatX echelon_kernel_basis(const MatX& A, double rel_tol = kRankTolerance, double scale = 0.0);

struct Allocation {
  Mat3X F;
  Mat3X M;
  Mat6X W;
  int rank_F = 0;
  int rank_M = 0;
  int rank_W = 0;
  bool fully_actuated = false;  // rank W = 6 (2.43)
  MatX A;                       // n x rank M, orthonormal, Im A = Im M^T (2.46)
  MatX B;                       // n x (n - rank M), orthonormal, Im B = Ker M (2.47)
  MatX T;                       // [A | B], orthogonal n x n
};

// Ranks, kernel and row-space bases decided on the normalized platform.
Allocation allocation(const Platform& platform);

namespace detail {
// row_space(A, rel_tol, scale) without the copy: the result stays valid until the next
// row_space call on this thread (a per-thread memo of the last few).
const RowSpace& row_space_view(const MatX& A, double rel_tol = kRankTolerance, double scale = 0.0);

// rank F, rank M, rank W of a normalized platform's matrices with the columns in
// `working` (nonzero entries) kept: W = [F; M] (lengths already in units of the platform).
struct Ranks {
  int F = 0, M = 0, W = 0;
};
Ranks ranks(const Mat3X& F, const Mat3X& M, const VecX& working);

// A validated platform in units of its scales (platform.hpp), with the matrices and
// input bounds every analysis starts from. Results computed from it rescale by
// scales.force (forces), scales.input (inputs, margins), scales.length (lengths).
struct Normalized {
  PlatformScales scales;
  Mat3X F, M;                // of the normalized platform
  VecX u_max;                // normalized bounds, 0 for the rotors in `failed`
  double hover_force = 0.0;  // f_h / scales.force
};
// Throws std::invalid_argument for an invalid platform or failed-rotor index.
Normalized normalize(const Platform& platform, const std::vector<int>& failed = {});
// The same for a platform validate() has accepted (not checked again: the hot paths of
// analyze() and sweep() validate each platform once); failed indices are still checked.
Normalized normalize_validated(const Platform& platform, const std::vector<int>& failed = {});
}  // namespace detail

}  // namespace gtmr
