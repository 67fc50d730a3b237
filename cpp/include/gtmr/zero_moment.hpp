// The zero-moment force polytope Z0 = { F u : u in U, M u = 0 } (docs/model.md
// section 3), exact, and the thesis's inner approximation (3.6)-(3.8).
//
// Z0 is the image under F of the slice S = { u : lo <= u <= hi, M u = 0 } of the
// input box. Every vertex of S is a basic solution: n - rank M inputs at a
// bound, the other rank M solved from M u = 0. The vertices of Z0 are images of
// vertices of S, so Z0 is the convex hull (polytope.hpp) of F applied to them.
#pragma once

#include <functional>
#include <vector>

#include "gtmr/allocation.hpp"
#include "gtmr/platform.hpp"
#include "gtmr/polytope.hpp"
#include "gtmr/types.hpp"

namespace gtmr {

// Enumerates the basic solutions of { u : lo <= u <= hi, M u = 0 }: calls
// visit(u) for every feasible one (vertices of the slice, possibly repeated when
// the slice is degenerate). M is k x n of any rank; lo <= hi (equal bounds fix an
// input). Feasibility is tested with an absolute tolerance of 1e-12 max(hi - lo).
void for_each_slice_vertex(const MatX& M, const VecX& lo, const VecX& hi,
                           const std::function<void(const VecX&)>& visit);

// The forces F u of the vertices of the zero-moment slice (3 x V, with repeats).
Mat3X zero_moment_points(const Platform& platform, const std::vector<int>& failed = {});

// Z0, exact (up to the tolerance of polytope.hpp): the wrench-slice construction
// (docs/model.md 3.2) where it applies, the enumeration with a hull otherwise.
Polytope zero_moment_polytope(const Platform& platform, const std::vector<int>& failed = {});
// Z0 by the enumeration alone (basic solutions of the slice, then their hull or the
// slice's image): the construction before the closed form, kept as its oracle.
Polytope zero_moment_polytope_enumerated(const Platform& platform, const std::vector<int>& failed = {});

// The thesis approximation (docs/model.md section 3): echelon kernel basis, each
// column shifted by its minimum times 1_n and scaled to u_max, hull of F w_S over
// the subset sums w_S, each scaled into the input box. Needs 1_n in Ker M;
// otherwise the result is empty (dimension -1).
Polytope zero_moment_polytope_thesis(const Platform& platform);
// Its volume alone (NaN when the construction does not apply), without the facets.
double zero_moment_volume_thesis(const Platform& platform);

namespace detail {
// The subspaces of the rank decisions for the working rotors of a normalized platform
// (docs/model.md section 8.2): N, orthonormal rows spanning Im M^T (zero on failed
// rotors), and Q, an orthonormal basis of F Ker M, the span of every zero-moment force.
// Equalities are imposed in them, so that rounding (a noise entry of M, a force rounded
// off a flat Z0) is never structure.
struct ZeroMomentSubspaces {
  MatX N;  // rank M x n
  MatX Q;  // 3 x dim Z0
};
ZeroMomentSubspaces zero_moment_subspaces(const Mat3X& F, const Mat3X& M, const VecX& u_max);
// F with its columns projected onto span Q when dim Z0 < 3 (F itself otherwise): the
// zero-moment forces of a flat (or point) Z0 are then exactly flat, not rounding-solid.
Mat3X in_span(const ZeroMomentSubspaces& subspaces, const Mat3X& F);

// The same for a normalized platform (allocation.hpp): bounds 0 <= u <= u_max
// (0 for failed rotors), ranks decided with the reference scale 1.
Mat3X zero_moment_points(const Mat3X& F, const Mat3X& M, const VecX& u_max);
Polytope zero_moment_polytope(const Mat3X& F, const Mat3X& M, const VecX& u_max);
Polytope zero_moment_polytope_enumerated(const Mat3X& F, const Mat3X& M, const VecX& u_max);
// The slice { X u : Y u = y0, u in U } of the wrench zonotope (docs/model.md 3.2): Z0 is
// wrench_slice(F, M, u_max, 0), the level-hover moments wrench_slice(M, F, u_max, f_h e3).
// Facets from the 5-subsets of generators spanning a hyperplane, each facet's corners from
// its 3-faces. Returns false, leaving `out` alone, where the slice is not generic (rank W < 6,
// a flat or empty slice, a surface check failing); the enumeration decides then.
bool wrench_slice(const Mat3X& X, const Mat3X& Y, const VecX& u_max, const Vec3& y0, Polytope& out);
// The thesis approximation and its volume for a normalized platform (no failed rotors),
// in normalized units.
Polytope zero_moment_polytope_thesis(const Normalized& platform);
double zero_moment_volume_thesis(const Normalized& platform);
}  // namespace detail

}  // namespace gtmr
