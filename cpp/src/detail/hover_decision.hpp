// Internal: the hover flag on a slice system the caller already has (hover.cpp), so that
// the failure sets of one platform share the full platform's factorisation (failure.cpp).
#pragma once

#include "detail/box_slice.hpp"
#include "gtmr/types.hpp"

namespace gtmr::detail {

// hoverable(F, M, u_max, f_h) (hover.hpp) with `slice` the slice system of
// { 0 <= u <= u_max, M u = 0 }, e.g. failure_slice_system of the full platform's.
bool hoverable(const Mat3X& F, const Mat3X& M, const VecX& u_max, double hover_force, const SliceSystem& slice);

}  // namespace gtmr::detail
