// Zonotopes Z = { G x : 0 <= x <= 1 } of a generator set G (d x n): exact volume
// in any dimension and, for d = 3, vertices and facets in closed form
// (docs/model.md section 3, thesis (3.3)-(3.4)). For the force set, G = F diag(u_max).
#pragma once

#include <vector>

#include "gtmr/types.hpp"

namespace gtmr {

// vol Z = sum over d-subsets S of |det G_S| (d = G.rows()). 0 when n < d or the
// generators do not span R^d.
double zonotope_volume(const MatX& generators);

// The 3-D zonotope in closed form. Parallel generators are merged and zero
// generators dropped (relative tolerance kRankTolerance). `dimension` is the
// rank of the generators (0..3). For dimension 3, every facet is the zonogon of
// the generators orthogonal to its normal and `A f <= b` is the irredundant
// H-representation with unit normals. For a lower dimension the H-representation
// describes the flat set: the normal of its plane (or lines) in both signs, plus
// the in-plane edge normals of a zonogon.
struct Zonotope3 {
  int dimension = 0;
  Mat3X vertices;                        // 3 x V
  MatX3 A;                               // m x 3 unit facet normals
  VecX b;                                // m offsets
  std::vector<std::vector<int>> facets;  // vertex indices of each facet, counter-clockwise seen from outside
};

Zonotope3 zonotope3(const Mat3X& generators);

}  // namespace gtmr
