// Convex 3-D polytopes: V- and H-representation, volume, half-space clip, radial
// function and the exact volume of the intersection with a ball.
//
// Built from points with CGAL's 3-D triangulation (exact predicates on the
// floating-point input, Epick kernel): its hull is the convex hull of the input
// exactly. Facets are then the maximal groups of hull triangles that are coplanar
// within kGeometryTolerance (relative to the diameter), so that rounding in the
// input (e.g. four vertices that are coplanar in exact arithmetic) does not
// split a facet or add spurious vertices; vertices are the corners of those
// facets. Inputs whose affine dimension is below 3 within kGeometryTolerance
// give a flat polytope (polygon, segment or point) with volume 0.
#pragma once

#include <array>
#include <vector>

#include "gtmr/types.hpp"

namespace gtmr {

constexpr double kGeometryTolerance = 1e-10;

struct Polytope {
  int dimension = -1;  // affine dimension 0..3, -1 when empty
  Mat3X vertices;      // 3 x V corners
  MatX3 A;             // m x 3 unit normals
  VecX b;              // m offsets: the polytope is { f : A f <= b }
  // Vertex indices of each facet, counter-clockwise seen from outside. For a
  // polygon (dimension 2) the single polygon, counter-clockwise about A.row(0).
  std::vector<std::vector<int>> facets;
  std::vector<std::array<int, 2>> edges;
  double volume = 0.0;
};

// The convex hull of the columns of `points` (3 x N). N = 0 gives an empty polytope.
Polytope convex_hull(const Mat3X& points);
// Its volume alone, without the facet structure: equal to convex_hull(points).volume.
// Both work in units of the largest coordinate, so they scale exactly with the input.
double convex_hull_volume(const Mat3X& points);
// The dimension (0..3) of the affine hull of the points as convex_hull decides it (within
// kGeometryTolerance of the largest coordinate); -1 for no points.
int affine_dimension(const Mat3X& points);

// The polytope scaled by `factor` > 0 about the origin (vertices, offsets, volume).
Polytope scaled(const Polytope& polytope, double factor);

// Largest signed violation max_k (a_k . x - b_k) (<= 0 inside).
double max_violation(const Polytope& polytope, const Vec3& x);
// The queries below throw std::invalid_argument for a non-finite point, direction, normal
// or offset (and a NaN tolerance or radius, a negative radius).
bool contains(const Polytope& polytope, const Vec3& x, double abs_tol);

// P intersected with { x : a . x <= b }, as a polytope.
Polytope clip(const Polytope& polytope, const Vec3& a, double b);
// vol(P intersected with { x : a . x <= b }) without building the clipped hull.
double clipped_volume(const Polytope& polytope, const Vec3& a, double b);

// max { s >= 0 : s d in P } for a direction d (any length; the result is in
// units of |d|). NaN when the origin is not in P.
double radial_function(const Polytope& polytope, const Vec3& direction);

// vol(P intersected with the ball of radius r >= 0 about the origin), exact (closed
// form per facet: cone from the origin, integral of min(1, r/|x|)^3 over the facet);
// r = inf gives vol(P).
double ball_intersection_volume(const Polytope& polytope, double radius);

// Area of a planar polygon given by its vertices in order, about unit normal n.
double polygon_area(const std::vector<Vec3>& polygon, const Vec3& normal);

}  // namespace gtmr
