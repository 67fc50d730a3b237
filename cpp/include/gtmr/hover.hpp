// Hover (MODEL.md section 4): level hover, static hoverability and its margin,
// hover and cap volumes, and the hover tilt curve delta_max(psi) with its
// extremes and the roll and pitch ranges - all exact, from the geometry of Z0.
#pragma once

#include <vector>

#include "gtmr/platform.hpp"
#include "gtmr/polytope.hpp"
#include "gtmr/types.hpp"

namespace gtmr {

// f_h = m g [N].
double hover_force(const Platform& platform);

// f_h e3 in Z0 (within kGeometryTolerance of its size).
bool level_hover(const Polytope& z0, double hover_force);

// Static hoverability (Michieletto, Ryll, Franchi): rank M = 3 over the working
// rotors and an input u with 0 < u_i < u_max,i, M u = 0, |F u| = f_h. The margin
// is the largest t such that t <= u_i <= u_max,i - t, M u = 0, |F u| = f_h is
// feasible (negative: by how much the bounds would have to widen). It is
// computed exactly: every vertex of the shrunk slice is affine in t, so the
// largest t at which the farthest zero-moment force still reaches f_h follows
// from one quadratic per basic solution; when the nearest force exceeds f_h
// instead (high thrust-to-weight), bisection on the exact nearest distance.
struct StaticHover {
  bool hoverable = false;
  int rank_M = 0;              // over the working rotors
  double margin = 0.0;         // [unit input]
  Vec3 direction = Vec3::UnitZ();  // body direction of the hover force at the margin
  // With `certify`: an input achieving the margin, from an exact LP (CGAL's
  // solver) at `direction`, and the LP's optimum (equals `margin`).
  VecX input;
  double lp_margin = 0.0;
  bool certified = false;
};

StaticHover static_hover(const Platform& platform, const std::vector<int>& failed = {}, bool certify = false);

namespace detail {
// The same from the allocation matrices and bounds (u_max,i = 0 for failed
// rotors), so that loops over failure sets build F and M once.
StaticHover static_hover(const Mat3X& F, const Mat3X& M, const VecX& u_max, double hover_force);
}  // namespace detail

// Exact LP (CGAL, exact arithmetic): max t s.t. M u = 0, F u = force,
// t <= u_i <= u_max,i - t for working rotors, u_i = 0 for failed ones.
// Returns false when infeasible for every t >= -max u_max.
bool hover_lp(const Platform& platform, const std::vector<int>& failed, const Vec3& force, double& t, VecX& u);

// vol(Z0 intersected with {f_z >= f_h}) [N^3].
double hover_volume(const Polytope& z0, double hover_force);
// vol(Z0 minus the ball of radius f_h) [N^3].
double cap_volume(const Polytope& z0, double hover_force);

// delta_max(psi) [rad]: the largest delta such that f_h d(delta', psi) is in Z0
// for every delta' in [0, delta], d = [sin delta cos psi, sin delta sin psi,
// cos delta]. pi when the whole meridian is feasible; NaN without level hover.
double tilt_limit(const Polytope& z0, double hover_force, double psi);
VecX tilt_curve(const Polytope& z0, double hover_force, const VecX& psi);

struct TiltLimits {
  double tilt_max;          // max over psi of delta_max [rad]
  double tilt_max_azimuth;  // psi at the maximum [rad]
  double tilt_omni;         // min over psi (reachable toward every azimuth) [rad]
  double tilt_omni_azimuth;
  double roll_min, roll_max;    // roll phi (R = Rx(phi)) reachable from level hover [rad]
  double pitch_min, pitch_max;  // pitch theta (R = Ry(theta)) [rad]
};

// tilt_omni in closed form (distance from e3 to the nearest spherical cap cut
// off by a facet); tilt_max over the exact candidates - the kinks of the curve
// (sphere-edge intersections), the meridians tangent to a cap (the curve jumps
// there) and the meridians opposite caps over the south pole (smooth maxima) -
// and a grid of `grid` azimuths refined by golden section to 1e-9 rad as a
// safety net. All NaN without level hover.
TiltLimits tilt_limits(const Polytope& z0, double hover_force, int grid = 36);

}  // namespace gtmr
