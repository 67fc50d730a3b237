// Hover (docs/model.md section 4): level hover, static hoverability and its margin,
// hover and cap volumes, and the hover tilt curve delta_max(psi) with its
// extremes and the roll and pitch ranges - all exact, from the geometry of Z0.
#pragma once

#include <vector>

#include "gtmr/option_limits.hpp"
#include "gtmr/platform.hpp"
#include "gtmr/polytope.hpp"
#include "gtmr/types.hpp"

namespace gtmr {

// f_h = m g [N].
double hover_force(const Platform& platform);

// f_h e3 in Z0 (within kGeometryTolerance of its size). This and every query below on Z0
// and f_h throw std::invalid_argument unless f_h is a finite number > 0 [N] and each
// azimuth psi is finite.
bool level_hover(const Polytope& z0, double hover_force);

// Static hoverability (Michieletto, Ryll, Franchi; docs/model.md section 4.2):
// rank M = 3 over the working rotors and a positive margin. The margin is the
// largest t such that some u with t <= u_i <= u_max,i - t (working rotors),
// u_i = 0 (failed rotors), M u = 0 has |F u| = f_h: the hover force at some
// attitude. Negative: by how much every bound would have to widen; -inf when no
// widening helps (F Ker M = {0} over the working rotors, e.g. no rotor working).
//
// The shrunk slice S(t) decreases with t, so the margin is min(t_far, t_near):
// t_far, where the farthest force of S(t) falls below f_h, exactly from the
// vertices of S(t) (affine in t per basic solution: one quadratic each); t_near,
// where the nearest force (CGAL's exact QP) rises above f_h, by regula falsi
// when it binds (high thrust-to-weight).
struct StaticHover {
  bool hoverable = false;
  int rank_M = 0;                  // over the working rotors
  double margin = 0.0;             // [unit input]
  Vec3 direction = Vec3::UnitZ();  // body direction of the hover force at the margin
  // An input at the margin: M u = 0, margin <= u_i <= u_max,i - margin, F u = f_h
  // direction (empty when no force reaches f_h). With `certify`, the exact LP (CGAL)
  // at `direction` gives `lp_margin`; `certified` when it equals `margin` within
  // 1e-9 max u_max, and `input` is then the LP's. Otherwise an independent
  // bisection on t over exact queries replaces the result (certified if its LP agrees).
  VecX input;
  double lp_margin = 0.0;
  bool certified = false;
};

StaticHover static_hover(const Platform& platform, const std::vector<int>& failed = {}, bool certify = false);

namespace detail {
// The same on a normalized platform (allocation.hpp: matrices, bounds with failed
// rotors at 0, f_h), so that loops over failure sets build F and M once. The margin
// is in normalized input units. Where the slices are scaled copies the margin and flag are
// scaled_slice_margin's (z0: the zero-moment polytope if the caller has it, else computed
// here), so every caller reports the same margin (docs/model.md 4.2).
StaticHover static_hover(const Mat3X& F, const Mat3X& M, const VecX& u_max, double hover_force, bool certify = false,
                         const Polytope* z0 = nullptr);
// static_hover's margin and flag alone (rank_M, margin, hoverable; no attitude or input):
// from z0 where the slices are scaled copies, else static_hover_parametric's. rank_M is
// that of M over the working rotors.
StaticHover static_hover_margin(const Mat3X& F, const Mat3X& M, const VecX& u_max, double hover_force, int rank_M,
                                const Polytope* z0 = nullptr);
// The exact method above without the certificate.
StaticHover static_hover_parametric(const Mat3X& F, const Mat3X& M, const VecX& u_max, double hover_force);
// static_hover_parametric(...).hoverable, ending the enumeration as soon as the flag is
// certain (usually after a few basic solutions when hoverable): the robustness flags' test.
bool hoverable(const Mat3X& F, const Mat3X& M, const VecX& u_max, double hover_force);
// The hover flag of a margin (docs/model.md 4.2): rank M = 3 and the margin above
// kGeometryTolerance times the largest u_max.
bool hover_flag(int rank_M, double margin, double umax_max);
// Whether every rotor works with one u_max and 1_n is in Ker M (every even-n GTMR): then
// the zero-moment slices S(t) = t 1 + (1 - 2 t / u_max) S(0) are scaled copies.
bool scaled_slices(const Mat3X& M, const VecX& u_max);
// The margin of static_hover_parametric from the zero-moment polytope z0 alone when the
// slices are scaled copies: the far side from z0's vertices (docs/model.md 4.2). False
// (margin untouched) when that does not apply or the near side is not settled by it.
bool scaled_slice_margin(const Polytope& z0, const Mat3X& F, const Mat3X& M, const VecX& u_max, double hover_force,
                         double& margin);
// The certification fallback: bisection on t, each step deciding exactly whether
// min |F u| <= f_h <= max |F u| over S(t) (QP and vertices). About 100 QPs.
StaticHover static_hover_bisection(const Mat3X& F, const Mat3X& M, const VecX& u_max, double hover_force);
// The equalities E u = e of a zero-moment input producing `force` (normalized), in the
// rank-decided rows of docs/model.md 4.2: [N; Q^T F] u = [0; Q^T force]. False when no rotor
// works or the force is off the span of Z0 by more than 1e-9 max(1, |force|).
bool hover_equalities(const Mat3X& F, const Mat3X& M, const VecX& u_max, const Vec3& force, MatX& E, VecX& e);
// hover_lp on a normalized platform (force in normalized units).
bool hover_lp(const Mat3X& F, const Mat3X& M, const VecX& u_max, const Vec3& force, double& t, VecX& u);
}  // namespace detail

// Exact LP (CGAL, exact arithmetic): max t s.t. M u = 0, F u = force,
// t <= u_i <= u_max,i - t for working rotors, u_i = 0 for failed ones. The
// equalities are taken in the subspaces of the rank decisions (docs/model.md 4.2):
// rows spanning Im M^T, and F u = force within the span of Z0 (a force off that
// span by more than 1e-9 of the force scale is unattainable). Returns false when
// infeasible for every t. Throws std::invalid_argument for a
// non-finite force.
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
// there: the limit beside the jump, the cap only touched) and the meridians
// opposite caps over the south pole (smooth maxima) - and a grid of `grid`
// azimuths as a safety net (docs/model.md 4.4). All NaN without level hover.
// The default azimuth grid (also ReportOptions::tilt_grid and analyze_failure's).
constexpr int kDefaultTiltGrid = 36;
// The accepted grids, the option limit "tilt_grid" (an integer >= 8) of the report and the
// sweep; tilt_limits throws std::invalid_argument for others.
const OptionLimit& tilt_grid_limit();
TiltLimits tilt_limits(const Polytope& z0, double hover_force, int grid = kDefaultTiltGrid);

}  // namespace gtmr
