// Internal: the exact linear and quadratic programs over the input box that several
// analyses share (CGAL's QP solver, exact arithmetic on the double data, Bland's pricing).
// Every program takes its equalities in rank-decided rows E u = e (full row rank), so that
// rounding in the platform's matrices is never a constraint (docs/model.md 4.2, 14).
#pragma once

#include <CGAL/QP_options.h>

#include "gtmr/types.hpp"

namespace gtmr::detail {

// Bland's pivoting rule: CGAL's default pricing can cycle on the degenerate programs of
// flat or nearly flat slices (seen: a QP that never returned); Bland's terminates.
CGAL::Quadratic_program_options bland_pricing();

// The margin LP: max t s.t. E u = e, t <= u_i <= u_max,i - t for the working inputs
// (u_max,i > 0), u_i = 0 for the others, t <= min u_max,i / 2 over the working ones; t is
// free below. E is k x n over all inputs. Returns false when no input is working or the
// equalities are inconsistent; u gets n entries.
bool margin_lp(const MatX& E, const VecX& e, const VecX& u_max, double& t, VecX& u);

// The input of S(t) with the smallest |F u| (docs/model.md 4.2): min |f|^2 s.t. F u - f = 0,
// N u = 0, lo <= u <= hi. Returns false when that set is empty; u gets n entries.
bool nearest_force_input(const Mat3X& F, const MatX& N, const VecX& lo, const VecX& hi, VecX& u);

// The least weighted effort: min sum_i weight_i (u_i - u_ref,i)^2 s.t. E u = e,
// -widen <= u_i <= u_max,i + widen (u_i = 0 where u_max,i = 0); weights > 0, widen >= 0.
// Returns false when infeasible; u gets n entries, `objective` the minimum.
bool least_effort_qp(const MatX& E, const VecX& e, const VecX& u_max, const VecX& weight, const VecX& u_ref, VecX& u,
                     double& objective, double widen = 0.0);

}  // namespace gtmr::detail

namespace gtmr::detail {
// The range [lo, hi] of c . u over { u : E u = e, 0 <= u_i <= u_max,i } (u_i = 0 where
// u_max,i = 0): two exact LPs. Returns false when the set is empty.
bool linear_range(const MatX& E, const VecX& e, const VecX& u_max, const VecX& c, double& lo, double& hi);
}  // namespace gtmr::detail
