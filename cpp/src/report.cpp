#include "gtmr/report.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "detail/box_slice.hpp"
#include "detail/exact_programs.hpp"
#include "detail/option_table.hpp"
#include "gtmr/allocation.hpp"
#include "gtmr/hover.hpp"
#include "gtmr/interrupt.hpp"
#include "gtmr/zero_moment.hpp"

namespace gtmr {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// Radius of the largest ball around x inside a solid polytope: its distance to the nearest
// facet plane, 0 when x is outside or the polytope is flat (docs/model.md 14).
double inner_radius(const Polytope& p, const Vec3& x) {
  if (p.dimension < 3 || p.b.size() == 0) return 0.0;
  return std::max(0.0, (p.b - p.A * x).minCoeff());
}

// The moments M u of the inputs that hover level, { M u : F u = f_h e3, u in U }, a slice of
// the wrench zonotope (wrench_slice); where that is not generic, M applied to the vertices
// of the slice of the input box (the equality homogenised by one input fixed at 1), then
// their hull. Normalized platform.
Polytope level_hover_moments(const detail::Normalized& q) {
  Polytope moments;
  if (detail::wrench_slice(q.M, q.F, q.u_max, Vec3(0.0, 0.0, q.hover_force), moments)) return moments;
  return detail::level_hover_moments_enumerated(q);
}
}  // namespace

Polytope detail::level_hover_moments_enumerated(const detail::Normalized& q) {
  const Eigen::Index n = q.u_max.size();
  MatX E(3, n + 1);
  E << q.F, Vec3(0.0, 0.0, -q.hover_force);
  VecX lo = VecX::Zero(n + 1), hi(n + 1);
  hi << q.u_max, 1.0;
  lo[n] = 1.0;
  std::vector<Vec3> pts;
  detail::visit_slice_vertices(E, lo, hi, [&](const VecX& u) { pts.push_back(q.M * u.head(n)); });
  Mat3X m(3, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = pts[i];
  return convex_hull(m);
}

namespace {

// min sum_i (c_f,i u_i)^2 / f_h^2 over u in U with F u = f_h e3, M u = 0 (CGAL's exact QP
// on the equalities of the hover LP, docs/model.md 4.2); NaN when no input hovers level.
double level_hover_effort(const detail::Normalized& q) {
  MatX E;
  VecX e;
  if (!detail::hover_equalities(q.F, q.M, q.u_max, Vec3(0.0, 0.0, q.hover_force), E, e)) return kNaN;
  const Eigen::Index n = q.u_max.size();
  VecX weight(n);
  for (Eigen::Index i = 0; i < n; ++i) weight[i] = q.u_max[i] > 0.0 ? q.F.col(i).squaredNorm() : 1.0;  // c_f,i^2
  const double fh2 = q.hover_force * q.hover_force;
  // Without the bounds the minimiser is u = D^-1 E^T (E D^-1 E^T)^-1 e (D = diag(weight));
  // when it lies in the box it is the QP's (usual at hover: no rotor at a bound), otherwise
  // the exact QP decides.
  const VecX dinv = weight.cwiseInverse();
  const MatX EDE = E * dinv.asDiagonal() * E.transpose();
  const Eigen::LDLT<MatX> ldlt(EDE);
  if (ldlt.info() == Eigen::Success) {
    const VecX u = dinv.asDiagonal() * (E.transpose() * ldlt.solve(e));
    bool inside = (E * u - e).cwiseAbs().maxCoeff() <= 1e-12;
    for (Eigen::Index i = 0; i < n && inside; ++i) inside = u[i] > 0.0 && u[i] < q.u_max[i];
    if (inside) return u.cwiseProduct(weight).dot(u) / fh2;
  }
  VecX u;
  double objective;
  if (detail::least_effort_qp(E, e, q.u_max, weight, VecX::Zero(n), u, objective)) return objective / fh2;
  // Level hover holds to 1e-10 (docs/model.md 4.1, 14): rounding can leave f_h e3 just
  // outside the image of U. The hover LP's margin t < 0 is then that deficit, and the QP
  // runs on U widened by 2 |t| (t is rounded to double), at least 8 ulps of the largest
  // bound (u_max + |t| can round back to u_max).
  double t;
  if (!detail::margin_lp(E, e, q.u_max, t, u) || !(t < 0.0)) return kNaN;
  const double widen = std::max(-2.0 * t, 8.0 * std::numeric_limits<double>::epsilon() * q.u_max.maxCoeff());
  if (!detail::least_effort_qp(E, e, q.u_max, weight, VecX::Zero(n), u, objective, widen)) return kNaN;
  return objective / fh2;
}
}  // namespace

const OptionLimits& report_option_limits() {
  using namespace detail;
  static const OptionLimits table = {
      one_of("failures", {0, 1, 2}, "list every failure set of size 1..failures", "0, 1 or 2"),
      integer_in("tilt_samples", 0, kNoBound, "", "points of the tilt curve over psi; 0: none"),
      tilt_grid_limit(),
  };
  return table;
}

double metric_value(const Report& r, const std::string& name) { return metric_info(name).value(r); }

void validate(const ReportOptions& o) {
  static const OptionLimits& t = report_option_limits();
  static const OptionLimit &failures = find_limit(t, "failures"), &tilt_samples = find_limit(t, "tilt_samples"),
                           &tilt_grid = find_limit(t, "tilt_grid");
  check(failures, o.failures);
  check(tilt_samples, o.tilt_samples);
  check(tilt_grid, o.tilt_grid);
  for (const std::string& m : o.metrics) metric_info(m);  // throws for unknown names
}

unsigned detail::report_stages(const ReportOptions& o) {
  if (o.metrics.empty()) return ~0u;  // a full report: every stage
  unsigned stages = 0u;
  for (const std::string& m : o.metrics) stages |= metric_info(m).stages;
  return stages;
}

Report analyze(const Platform& platform, const ReportOptions& o) {
  validate(platform);
  check_analysis_rotors(static_cast<int>(platform.rotors.size()));
  validate(o);
  return detail::analyze_validated(platform, o, detail::report_stages(o));
}

Report detail::analyze_validated(const Platform& platform, const ReportOptions& o, unsigned stages) {
  Platform reduced;
  if (!o.failed.empty()) {
    reduced = without_rotors(platform, o.failed);
    if (reduced.rotors.empty())
      throw std::invalid_argument("failed: every rotor is off; expected at least one working rotor");
    validate(reduced);  // another platform: its scales are those of the remaining rotors
  }
  const Platform& p = o.failed.empty() ? platform : reduced;
  const bool full = o.metrics.empty();
  auto need = [&](unsigned stage) { return (stages & stage) != 0; };

  // Every decision on the normalized platform, every result rescaled (docs/model.md 8.2).
  const detail::Normalized q = detail::normalize_validated(p);
  const double f = q.scales.force, L = q.scales.length, us = q.scales.input;
  const double f3 = f * f * f, fl3 = f3 * L * L * L;
  Report r;
  const int n = static_cast<int>(p.rotors.size());
  const detail::Ranks ranks = detail::ranks(q.F, q.M, q.u_max);
  r.rank_F = ranks.F;
  r.rank_M = ranks.M;
  r.rank_W = ranks.W;
  r.fully_actuated = ranks.W == 6;
  {
    // Singular values of [F; M/l] over the working rotors (docs/model.md 14), from the
    // normalized matrices: [F; M/l] = (force / input) [F_n; M_n length / l].
    const double l = characteristic_length(p);
    Mat6X X(6, n);
    X << q.F * q.u_max.cwiseSign().asDiagonal(), q.M * q.u_max.cwiseSign().asDiagonal() * (l > 0.0 ? L / l : 1.0);
    const VecX sv = ranks.W == 6 ? detail::row_space_view(X, kRankTolerance, 1.0).singular_values : VecX();
    r.wrench_sigma_min = ranks.W == 6 ? sv[5] * f / us : 0.0;
    r.wrench_condition = ranks.W == 6 ? sv[0] / sv[5] : kInf;
  }
  // Volumes of sets that are flat up to rounding are 0, not the rounding's volume.
  const Mat3X GF = q.F * q.u_max.asDiagonal(), GM = q.M * q.u_max.asDiagonal();
  if (need(kStageForceZonotope)) r.force_volume = ranks.F == 3 ? zonotope_volume(GF) * f3 : 0.0;
  if (need(kStageMomentZonotope)) r.moment_volume = ranks.M == 3 ? zonotope_volume(GM) * fl3 : 0.0;
  if (need(kStageWrenchZonotope)) {
    Mat6X GW(6, n);
    GW << GF, GM;
    r.wrench_volume = ranks.W == 6 ? zonotope_volume(GW) * f3 * fl3 : 0.0;
  }
  if (full) {
    r.force_zonotope = zonotope3(GF);
    r.force_zonotope.vertices *= f;
    r.force_zonotope.b *= f;
  }

  r.hover_force = hover_force(p);
  const double fh = q.hover_force;  // normalized
  Polytope z0;                      // normalized; dimension -1 when not computed
  if (need(kStageZeroMoment)) {
    z0 = detail::zero_moment_polytope(q.F, q.M, q.u_max);
    if (full) r.z0 = scaled(z0, f);  // the object only in a full report; the metrics as scaled() gives them
    r.z0_volume = z0.volume * f3;
    r.z0_vertices = static_cast<int>(z0.vertices.cols());
    r.max_force = z0.vertices.cols() > 0 ? (z0.vertices * f).colwise().norm().maxCoeff() : 0.0;
    r.level_hover = level_hover(z0, fh);
    r.force_radius = r.level_hover ? inner_radius(z0, Vec3(0.0, 0.0, fh)) * f : 0.0;
    if (need(kStageHoverMoments))
      r.moment_radius = r.level_hover ? inner_radius(level_hover_moments(q), Vec3::Zero()) * f * L : 0.0;
    if (need(kStageHoverEffort)) r.hover_effort = r.level_hover ? level_hover_effort(q) : kNaN;
    if (need(kStageHoverVolume)) r.hover_volume = hover_volume(z0, fh) * f3;
    if (need(kStageCapVolume)) r.cap_volume = cap_volume(z0, fh) * f3;
    if (need(kStageTilt)) {
      const TiltLimits t = tilt_limits(z0, fh, o.tilt_grid);
      r.tilt_max = t.tilt_max;
      r.tilt_omni = t.tilt_omni;
      r.tilt_max_azimuth = t.tilt_max_azimuth;
      r.tilt_omni_azimuth = t.tilt_omni_azimuth;
      r.roll_min = t.roll_min;
      r.roll_max = t.roll_max;
      r.pitch_min = t.pitch_min;
      r.pitch_max = t.pitch_max;
    }
    if (full && o.tilt_samples > 0) {
      r.tilt_psi = VecX::LinSpaced(o.tilt_samples, -M_PI, M_PI - 2.0 * M_PI / o.tilt_samples);
      r.tilt_delta = tilt_curve(z0, fh, r.tilt_psi);
    }
  }
  if (need(kStageThesis)) {
    if (full) {
      const Polytope z = detail::zero_moment_polytope_thesis(q);
      r.z0_thesis = z.dimension < 0 ? z : scaled(z, f);
      // The metric as the sweep computes it (the polytope's own volume agrees within 1e-12).
      r.z0_volume_thesis = r.z0_thesis.dimension < 0 ? kNaN : detail::zero_moment_volume_thesis(q) * f3;
    } else {
      r.z0_volume_thesis = detail::zero_moment_volume_thesis(q) * f3;  // metrics only: no facets needed
    }
  }
  if (need(kStageStaticHover)) {
    // One margin rule in every mode (docs/model.md 4.2), with the Z0 already computed; the
    // attitude and the certified inputs only in a full report.
    const Polytope* known = z0.dimension >= 0 ? &z0 : nullptr;
    const StaticHover sh = full ? detail::static_hover(q.F, q.M, q.u_max, fh, o.certify, known)
                                : detail::static_hover_margin(q.F, q.M, q.u_max, fh, ranks.M, known);
    r.hoverable = sh.hoverable;
    r.hover_margin = sh.margin * us;
    r.hover_direction = sh.direction;
    if (sh.certified) r.hover_input = sh.input * us;
    if (full && o.certify && r.level_hover) {
      double t;
      VecX u;
      if (detail::hover_lp(q.F, q.M, q.u_max, Vec3(0, 0, fh), t, u)) r.level_input = u * us;
    }
  }
  // Failure table (full report) and robustness flags.
  if (full) {
    for (int k = 1; k <= std::min(o.failures, n); ++k)
      for (const auto& s : failure_sets(n, k)) {
        poll_interrupt(static_cast<std::size_t>(n));
        r.failures.push_back(detail::analyze_failure(q, s, o.tilt_grid));
      }
  }
  auto robust_from_table = [&](int k) -> std::optional<bool> {
    bool any = false, all = true;
    for (const FailureCase& c : r.failures)
      if (static_cast<int>(c.failed.size()) == k) {
        any = true;
        all = all && c.hoverable;
      }
    if (!any) return std::nullopt;
    return all;
  };
  if (need(kStageRobust1)) {
    r.robust1 = robust_from_table(1);
    if (!r.robust1) r.robust1 = n >= 1 ? detail::robust_to_failures(q, 1) : false;
  }
  if (need(kStageRobust2) && (!full || o.failures >= 2 || o.robust2)) {
    r.robust2 = robust_from_table(2);
    if (!r.robust2) r.robust2 = n >= 2 ? detail::robust_to_failures(q, 2) : false;
  }
  return r;
}

}  // namespace gtmr
