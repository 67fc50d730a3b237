// Allocation matrices F, M, W = [F; M], ranks, and the force-moment decoupling
// T = [A | B] of MODEL.md section 2 (thesis (2.23)-(2.51)).
#pragma once

#include "gtmr/platform.hpp"
#include "gtmr/types.hpp"

namespace gtmr {

// Relative rank tolerance: a singular value counts when it exceeds
// kRankTolerance times the largest singular value of the matrix. It absorbs the
// rounding of cos(pi/2) ~ 6e-17 and similar, and keeps rank decisions stable.
constexpr double kRankTolerance = 1e-10;

// Column i: c_f,i z_i (2.23).
Mat3X force_matrix(const Platform& platform);
// Column i: c_f,i p_i x z_i + s_i kappa_i z_i (2.26)-(2.27).
Mat3X moment_matrix(const Platform& platform);
// W = [F; M] (2.30).
Mat6X wrench_matrix(const Platform& platform);

int numerical_rank(const MatX& A, double rel_tol = kRankTolerance);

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
RowSpace row_space(const MatX& A, double rel_tol = kRankTolerance);
// Orthonormal basis (columns) of Ker A.
MatX kernel_basis(const MatX& A, double rel_tol = kRankTolerance);
// Orthonormal basis (columns) of Im A^T, the orthogonal complement of Ker A.
MatX row_space_basis(const MatX& A, double rel_tol = kRankTolerance);
// The kernel basis SageMath returns: the columns of the transposed reduced row
// echelon form of any kernel basis, so that the first rows are the identity in
// the generic case (thesis (3.6)).
MatX echelon_kernel_basis(const MatX& A, double rel_tol = kRankTolerance);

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

Allocation allocation(const Platform& platform);

}  // namespace gtmr
