// Internal: the part of a convex polygon on one side of a plane (Sutherland-Hodgman), for
// every caller that clips facet polygons (the clipped volume, the wrench slice's facets).
#pragma once

#include <cstddef>
#include <vector>

#include "gtmr/types.hpp"

namespace gtmr::detail {

// The part of the convex polygon `poly` with a . x <= b into `out`, in the same order.
// Corners are of any type C whose point is point(c); the corner made on the edge p -> q
// at p + t (q - p) is cut(p, q, t, entering), entering when p is inside. Returns false,
// `out` untouched, when the plane cuts nothing off. `side` is a buffer for the corners'
// signed distances.
template <class C, class Point, class Cut>
bool clip_convex_polygon(const std::vector<C>& poly, const Vec3& a, double b, std::vector<double>& side,
                         std::vector<C>& out, Point point, Cut cut) {
  const std::size_t m = poly.size();
  side.resize(m);
  bool outside = false;
  for (std::size_t k = 0; k < m; ++k) {
    side[k] = a.dot(point(poly[k])) - b;
    outside = outside || side[k] > 0.0;
  }
  if (!outside) return false;
  out.clear();
  for (std::size_t k = 0; k < m; ++k) {
    const C& p = poly[k];
    const C& q = poly[(k + 1) % m];
    const double sp = side[k], sq = side[(k + 1) % m];
    if (sp <= 0.0) out.push_back(p);
    if ((sp < 0.0 && sq > 0.0) || (sp > 0.0 && sq < 0.0)) out.push_back(cut(p, q, sp / (sp - sq), sp < 0.0));
  }
  return true;
}

}  // namespace gtmr::detail
