// Internal: plumbing shared by the sources that build or read a Polytope (convex hulls,
// the zero-moment polytope, the polytope queries and the ball integral).
#pragma once

#include <cstddef>
#include <vector>

#include "gtmr/polytope.hpp"
#include "gtmr/types.hpp"

namespace gtmr::detail {

// The vertices of facet k in their order (counter-clockwise seen from outside), into `pts`
// (a buffer the caller keeps from one facet to the next).
inline void facet_points(const Polytope& poly, std::size_t k, std::vector<Vec3>& pts) {
  pts.clear();
  for (int i : poly.facets[k]) pts.push_back(poly.vertices.col(i));
}

}  // namespace gtmr::detail
