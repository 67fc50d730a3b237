// Wrench allocation under saturation (docs/model.md section 14): the input u with
// 0 <= u <= u_max (failed rotors at 0) that produces a desired body wrench w = [f; m],
// the feasibility of w with its margin, and, when w is not attainable, the attainable
// wrench closest to it.
//
// The QPs are solved by HPIPM's dense interior-point solver; the feasibility decision and
// the margin by CGAL's exact LP (exact arithmetic on the double data), with CGAL's exact QP
// as the fallback when HPIPM does not converge (a solution set on the boundary of W U).
// WrenchAllocator allocates its memory once, so that a controller can call it at a high
// rate (margin = false: HPIPM only, no CGAL, no heap allocation per call).
#pragma once

#include <memory>
#include <vector>

#include "gtmr/option_limits.hpp"
#include "gtmr/platform.hpp"
#include "gtmr/types.hpp"

namespace gtmr {

enum class AllocationStatus {
  feasible_unique,  // exactly one input in the bounds produces w
  feasible,         // a family of inputs produces w; the least-effort one is returned
  infeasible,       // w is not in W U; the closest attainable wrench is produced
};
// "feasible_unique", "feasible" or "infeasible".
const char* allocation_status_name(AllocationStatus status);

struct AllocationOptions {
  std::vector<int> failed;  // rotors (0-based) held at u = 0
  // Effort |u - u_ref|_R = sqrt(sum_i R_i (u_i - u_ref,i)^2) [unit input]: R (n, > 0;
  // empty: ones) and u_ref (n, finite; empty: zeros).
  VecX effort_weights;
  VecX reference;
  // Norm of the wrench error when w is not attainable: sum_k q_k (w_k - W u)_k^2 with
  // q (6, > 0) in 1/N^2 and 1/(N m)^2; empty: q = [1, 1, 1, 1/l^2, 1/l^2, 1/l^2],
  // l = characteristic_length (1 m when 0), so that a moment error of l N m weighs
  // like a force error of 1 N.
  VecX wrench_weights;
  // Decide feasibility and compute the margin with CGAL's exact LP (true), or decide
  // from HPIPM's equality-constrained QP alone, margin NaN (false: the fast path).
  bool margin = true;
};

// Limits of each entry of the weight and reference vectors (option_limits.hpp).
const OptionLimits& allocation_option_limits();

struct AllocationResult {
  AllocationStatus status = AllocationStatus::infeasible;
  VecX input;           // n [unit input], failed rotors 0
  Vec6 wrench;          // W input: [f (N); m (N m)], the closest attainable wrench when infeasible
  Vec6 residual;        // requested - achieved wrench
  double effort = 0.0;  // |input - u_ref|_R [unit input]
  // Largest t with t <= u_i <= u_max,i - t (working rotors) for some u producing w
  // (at most min u_max,i / 2); negative: by how much every bound must widen for w to be
  // attainable; -inf when no widening helps (w not in Im W); NaN when margin = false.
  double margin = 0.0;    // [unit input]
  int qp_status = 0;      // HPIPM's status of the QP that gave the input (0 success), -1: CGAL's exact QP,
                          // -2: the exact LP's input (feasible within the tolerance only, on the boundary)
  int qp_iterations = 0;  // HPIPM's interior-point iterations
};

// A platform's allocator: the matrices, rank decisions and HPIPM workspaces set up once.
// Throws std::invalid_argument for an invalid platform, failed index or option.
class WrenchAllocator {
 public:
  explicit WrenchAllocator(const Platform& platform, const AllocationOptions& options = {});
  ~WrenchAllocator();
  WrenchAllocator(WrenchAllocator&&) noexcept;
  WrenchAllocator& operator=(WrenchAllocator&&) noexcept;

  // The allocation of `wrench` [N, N m] into `result`, whose storage is reused (with
  // margin = false no heap allocation after the first call). Throws std::invalid_argument
  // for a non-finite wrench.
  void allocate(const Vec6& wrench, AllocationResult& result);
  AllocationResult allocate(const Vec6& wrench);

  int rotors() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// WrenchAllocator(platform, options).allocate(wrench).
AllocationResult allocate(const Platform& platform, const Vec6& wrench, const AllocationOptions& options = {});

// The wrench of static hover at roll phi and pitch theta [rad] (yaw does not matter):
// [f_h R^T e3; 0] with R = Ry(theta) Rx(phi), R^T e3 = [-sin theta, sin phi cos theta,
// cos phi cos theta] (docs/model.md 4.4).
Vec6 hover_wrench(const Platform& platform, double roll, double pitch);

}  // namespace gtmr
