#include "gtmr/hover.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <CGAL/Gmpzf.h>
#include <CGAL/QP_functions.h>
#include <CGAL/QP_models.h>

#include "box_slice.hpp"
#include "gtmr/allocation.hpp"
#include "gtmr/zero_moment.hpp"

namespace gtmr {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

double polytope_scale(const Polytope& p) {
  return p.vertices.cols() > 0 ? std::max(p.vertices.cwiseAbs().maxCoeff(), 1e-300) : 1e-300;
}

// Distance from the origin to a convex polytope, and the nearest point's direction.
double origin_distance(const Polytope& p, Vec3& nearest) {
  if (p.dimension < 0) return kInf;
  if (p.dimension == 0) { nearest = p.vertices.col(0); return nearest.norm(); }
  const double tol = kGeometryTolerance * polytope_scale(p);
  if (max_violation(p, Vec3::Zero()) <= tol) { nearest = Vec3::Zero(); return 0.0; }
  double best = kInf;
  auto consider = [&](const Vec3& x) {
    if (x.norm() < best) { best = x.norm(); nearest = x; }
  };
  for (const auto& e : p.edges) {
    const Vec3 a = p.vertices.col(e[0]), b = p.vertices.col(e[1]);
    const Vec3 d = b - a;
    const double L2 = d.squaredNorm();
    const double s = L2 > 0.0 ? std::clamp(-a.dot(d) / L2, 0.0, 1.0) : 0.0;
    consider(a + s * d);
  }
  // Facet interiors: the foot of the perpendicular, when inside the facet polygon.
  for (std::size_t k = 0; k < p.facets.size(); ++k) {
    const auto& f = p.facets[k];
    if (f.size() < 3) continue;
    Vec3 a;
    if (p.dimension == 3) a = p.A.row(static_cast<Eigen::Index>(k)).transpose();
    else a = p.A.row(0).transpose();
    const Vec3 foot = a * a.dot(p.vertices.col(f[0]));
    bool inside = true;
    for (std::size_t j = 0; j < f.size() && inside; ++j) {
      const Vec3 v = p.vertices.col(f[j]), w = p.vertices.col(f[(j + 1) % f.size()]);
      inside = a.dot((w - v).cross(foot - v)) >= -tol * (w - v).norm();
    }
    if (inside) consider(foot);
  }
  return best;
}

// Vertices of the zero-moment polytope with the working inputs in [t, u_max - t].
Polytope shrunk_zero_moment(const Mat3X& F, const Mat3X& M, const VecX& umax, const std::vector<char>& working, double t) {
  const Eigen::Index n = umax.size();
  VecX lo = VecX::Zero(n), hi = VecX::Zero(n);
  for (Eigen::Index i = 0; i < n; ++i)
    if (working[static_cast<std::size_t>(i)]) { lo[i] = t; hi[i] = umax[i] - t; }
  std::vector<Vec3> pts;
  for_each_slice_vertex(M, lo, hi, [&](const VecX& u) { pts.push_back(F * u); });
  Mat3X P(3, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) P.col(static_cast<Eigen::Index>(i)) = pts[i];
  return convex_hull(P);
}

}  // namespace

double hover_force(const Platform& p) { return p.mass * p.g; }

bool level_hover(const Polytope& z0, double fh) {
  if (z0.dimension < 0) return false;
  return max_violation(z0, Vec3(0, 0, fh)) <= kGeometryTolerance * std::max(polytope_scale(z0), fh);
}

StaticHover static_hover(const Platform& p, const std::vector<int>& failed, bool certify) {
  validate(p);
  VecX lo, umax;
  input_bounds(p, failed, lo, umax);
  StaticHover out = detail::static_hover(force_matrix(p), moment_matrix(p), umax, hover_force(p));
  if (certify) out.certified = hover_lp(p, failed, hover_force(p) * out.direction, out.lp_margin, out.input);
  return out;
}

StaticHover detail::static_hover(const Mat3X& F, const Mat3X& M, const VecX& umax, double fh) {
  const int n = static_cast<int>(umax.size());
  std::vector<char> working(static_cast<std::size_t>(n));
  double umax_max = 0.0, t_hi = kInf;
  int n_working = 0;
  for (int i = 0; i < n; ++i) {
    working[static_cast<std::size_t>(i)] = umax[i] > 0.0;
    if (umax[i] > 0.0) {
      ++n_working;
      umax_max = std::max(umax_max, umax[i]);
      t_hi = std::min(t_hi, 0.5 * umax[i]);
    }
  }
  StaticHover out;
  if (n_working == 0) {
    out.margin = -0.0;
    return out;
  }
  const double t_lo = -umax_max;
  const double slack = 1e-12 * umax_max;  // rounding of the basic solutions
  constexpr double kFlat = 1e-12;         // |d u_B / d t| - 1 below this: the bound does not move with t

  // Farthest-force limit: sup t with max |F u| over the shrunk slice >= f_h.
  // The free inputs of the slice are the working rotors: its rank is rank M over them.
  const detail::SliceSystem sys = detail::slice_system(M, VecX::Zero(n), umax);
  out.rank_M = sys.rank;
  double best = -kInf;
  bool best_at_end = false;  // the best t is the end of a vertex's range with |F u| > f_h there
  Vec3 best_dir = Vec3::UnitZ();
  using Forces = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, detail::kMaxFree>;
  Forces G;
  detail::FreeVec c0, c1;
  detail::SmallVec a0, a1;
  detail::for_each_basis(sys, [&](const detail::SliceBasis& b) {
    const int r = b.r, m = b.m;
    auto basic = [&](int j) { return sys.free[static_cast<std::size_t>(b.basic[static_cast<std::size_t>(j)])]; };
    auto nonbasic = [&](int j) { return sys.free[static_cast<std::size_t>(b.nonbasic[static_cast<std::size_t>(j)])]; };
    Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 3> FB(3, r);
    for (int j = 0; j < r; ++j) FB.col(j) = F.col(basic(j));
    G.resize(3, m);
    for (int j = 0; j < m; ++j) G.col(j) = F.col(nonbasic(j));
    G.noalias() -= FB * b.K;
    // Nonbasic inputs: u_N(t) = c0 + t c1 (at the lower bound: t; upper: u_max - t).
    c0.setZero(m);
    c1.setOnes(m);
    a0 = b.x0;               // u_B(t) = a0 + t a1
    a1 = -(b.K * c1);
    Vec3 f0 = FB * b.x0, f1 = G * c1;  // F u(t) = f0 + t f1
    const unsigned long count = 1ul << m;
    for (unsigned long pattern = 0; pattern < count; ++pattern) {
      if (pattern > 0) {
        const int j = __builtin_ctzl(pattern);
        const double um = umax[nonbasic(j)];
        const double dc0 = c0[j] == 0.0 ? um : -um, dc1 = c1[j] > 0.0 ? -2.0 : 2.0;
        c0[j] += dc0;
        c1[j] += dc1;
        a0.noalias() -= b.K.col(j) * dc0;
        a1.noalias() -= b.K.col(j) * dc1;
        f0.noalias() += G.col(j) * dc0;
        f1.noalias() += G.col(j) * dc1;
      }
      // Where is the basic solution inside the shrunk bounds? Degenerate slices put
      // several bounds through the same t (often t = 0); rounding in a0, a1 must not
      // empty such a range, so the bounds get a slack at the rounding level.
      double lo_t = t_lo, hi_t = t_hi;
      for (int j = 0; j < r && lo_t <= hi_t; ++j) {
        const double ub = umax[basic(j)];
        // t <= a0 + t a1  and  a0 + t a1 <= u_max - t
        const double k1 = 1.0 - a1[j], r1 = a0[j] + slack;
        const double k2 = 1.0 + a1[j], r2 = ub - a0[j] + slack;
        if (k1 > kFlat) hi_t = std::min(hi_t, r1 / k1);
        else if (k1 < -kFlat) lo_t = std::max(lo_t, r1 / k1);
        else if (r1 < 0.0) hi_t = -kInf;
        if (k2 > kFlat) hi_t = std::min(hi_t, r2 / k2);
        else if (k2 < -kFlat) lo_t = std::max(lo_t, r2 / k2);
        else if (r2 < 0.0) hi_t = -kInf;
      }
      if (lo_t > hi_t || hi_t <= best) continue;
      // Largest t in [lo_t, hi_t] with |f0 + t f1| >= f_h.
      const double A = f1.squaredNorm(), B = 2.0 * f0.dot(f1), C = f0.squaredNorm() - fh * fh;
      const double q_end = (A * hi_t + B) * hi_t + C;
      double t_star;
      bool at_end = false;
      if (q_end >= 0.0) {
        t_star = hi_t;
        at_end = q_end > 1e-12 * fh * fh;
      } else if (A > 0.0) {
        const double disc = std::max(B * B - 4.0 * A * C, 0.0);
        t_star = B > 0.0 ? (-B - std::sqrt(disc)) / (2.0 * A) : 2.0 * C / (-B + std::sqrt(disc));
        if (t_star < lo_t) continue;
      } else if (B < 0.0) {
        t_star = -C / B;
        if (t_star < lo_t) continue;
      } else {
        continue;
      }
      if (t_star > best) {
        best = t_star;
        best_at_end = at_end;
        const Vec3 f = f0 + t_star * f1;
        if (f.norm() > 0.0) best_dir = f.normalized();
      }
    }
  });
  double margin = std::isfinite(best) ? best : t_lo;
  // Snap rounding noise around a margin of exactly zero (degenerate slices).
  if (std::abs(margin) <= kGeometryTolerance * umax_max) margin = 0.0;
  Vec3 dir = best_dir;

  // Nearest-force limit: min |F u| over the shrunk slice <= f_h. Where the
  // farthest force equals f_h at the margin this holds by itself; it can only
  // bind where the slice ends with every force above f_h (high thrust-to-weight).
  if (margin > 0.0 && best_at_end) {
    Vec3 nearest;
    if (origin_distance(shrunk_zero_moment(F, M, umax, working, margin), nearest) > fh) {
      double a = 0.0, bnd = margin;
      for (int it = 0; it < 60 && bnd - a > 1e-13 * umax_max; ++it) {
        const double mid = 0.5 * (a + bnd);
        if (origin_distance(shrunk_zero_moment(F, M, umax, working, mid), nearest) <= fh) a = mid;
        else bnd = mid;
      }
      margin = a;
      origin_distance(shrunk_zero_moment(F, M, umax, working, margin), nearest);
      if (nearest.norm() > 0.0) dir = nearest.normalized();
    }
  }
  out.margin = margin;
  out.direction = dir;
  out.hoverable = out.rank_M == 3 && margin > kGeometryTolerance * umax_max;
  return out;
}

bool hover_lp(const Platform& p, const std::vector<int>& failed, const Vec3& force, double& t, VecX& u) {
  validate(p);
  const int n = static_cast<int>(p.rotors.size());
  VecX lo, umax;
  input_bounds(p, failed, lo, umax);
  const Mat3X F = force_matrix(p), M = moment_matrix(p);
  using Program = CGAL::Quadratic_program<double>;
  Program lp(CGAL::SMALLER, false, 0.0, false, 0.0);
  const int T = n;  // variable index of t
  double umax_max = 0.0, t_hi = kInf;
  int row = 0;
  for (int k = 0; k < 3; ++k, ++row) {
    for (int i = 0; i < n; ++i) lp.set_a(i, row, M(k, i));
    lp.set_b(row, 0.0);
    lp.set_r(row, CGAL::EQUAL);
  }
  for (int k = 0; k < 3; ++k, ++row) {
    for (int i = 0; i < n; ++i) lp.set_a(i, row, F(k, i));
    lp.set_b(row, force[k]);
    lp.set_r(row, CGAL::EQUAL);
  }
  for (int i = 0; i < n; ++i) {
    if (umax[i] == 0.0) {
      lp.set_l(i, true, 0.0);
      lp.set_u(i, true, 0.0);
      continue;
    }
    umax_max = std::max(umax_max, umax[i]);
    t_hi = std::min(t_hi, 0.5 * umax[i]);
    lp.set_a(T, row, 1.0);  // t - u_i <= 0
    lp.set_a(i, row, -1.0);
    lp.set_b(row++, 0.0);
    lp.set_a(T, row, 1.0);  // t + u_i <= u_max
    lp.set_a(i, row, 1.0);
    lp.set_b(row++, umax[i]);
  }
  if (umax_max == 0.0) return false;
  lp.set_l(T, true, -umax_max);
  lp.set_u(T, true, t_hi);
  lp.set_c(T, -1.0);
  const CGAL::Quadratic_program_solution<CGAL::Gmpzf> s = CGAL::solve_linear_program(lp, CGAL::Gmpzf());
  if (!s.is_optimal()) return false;
  u.resize(n);
  auto it = s.variable_values_begin();
  for (int i = 0; i < n; ++i, ++it) u[i] = CGAL::to_double(*it);
  t = CGAL::to_double(*it);
  return true;
}

double hover_volume(const Polytope& z0, double fh) { return clipped_volume(z0, Vec3(0, 0, -1), -fh); }

double cap_volume(const Polytope& z0, double fh) {
  if (z0.dimension < 3) return 0.0;
  return std::max(0.0, z0.volume - ball_intersection_volume(z0, fh));
}

namespace {

// The facets that the sphere of radius f_h can cross, in the form used by the
// tilt computations (structure of arrays): a . d > beta is a violation, beta = b / f_h.
struct TiltFacets {
  bool level = false;
  std::vector<double> ax, ay, az, beta;
};

TiltFacets tilt_facets(const Polytope& z0, double fh) {
  TiltFacets t;
  t.level = level_hover(z0, fh) && fh > 0.0;
  if (!t.level) return t;
  for (Eigen::Index k = 0; k < z0.A.rows(); ++k) {
    const double beta = z0.b[k] / fh;
    if (beta >= 1.0) continue;  // never reached: a . d <= 1
    t.ax.push_back(z0.A(k, 0));
    t.ay.push_back(z0.A(k, 1));
    t.az.push_back(z0.A(k, 2));
    t.beta.push_back(std::max(beta, z0.A(k, 2)));  // level hover holds: absorb rounding at delta = 0
  }
  return t;
}

// Smallest tau = tan(delta / 2) >= 0 where s sin(delta) + q cos(delta) > beta,
// given q <= beta; +inf when never. (With tau, the condition is the quadratic
// -(beta + q) tau^2 + 2 s tau + (q - beta) > 0.)
inline double entry_tau(double s, double q, double beta) {
  const double a2 = -(beta + q), a1 = 2.0 * s, a0 = q - beta;
  const double D = a1 * a1 - 4.0 * a2 * a0;
  if (a2 > 0.0) return a1 >= 0.0 ? -2.0 * a0 / (a1 + std::sqrt(D)) : (-a1 + std::sqrt(D)) / (2.0 * a2);
  if (a1 > 0.0 && D > 0.0) return -2.0 * a0 / (a1 + std::sqrt(D));
  return kInf;
}

double tilt_at(const TiltFacets& t, double psi) {
  if (!t.level) return kNaN;
  const double c = std::cos(psi), sn = std::sin(psi);
  double tau = kInf;
  const std::size_t m = t.beta.size();
  for (std::size_t k = 0; k < m; ++k) tau = std::min(tau, entry_tau(t.ax[k] * c + t.ay[k] * sn, t.az[k], t.beta[k]));
  return std::isinf(tau) ? M_PI : 2.0 * std::atan(tau);
}

}  // namespace

double tilt_limit(const Polytope& z0, double fh, double psi) { return tilt_at(tilt_facets(z0, fh), psi); }

VecX tilt_curve(const Polytope& z0, double fh, const VecX& psi) {
  const TiltFacets t = tilt_facets(z0, fh);
  VecX out(psi.size());
  for (Eigen::Index i = 0; i < psi.size(); ++i) out[i] = tilt_at(t, psi[i]);
  return out;
}

TiltLimits tilt_limits(const Polytope& z0, double fh, int grid) {
  TiltLimits L{kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN, kNaN};
  const TiltFacets t = tilt_facets(z0, fh);
  if (!t.level) return L;
  // Omnidirectional tilt: angular distance from e3 to the nearest cap {d : a . d > beta}.
  L.tilt_omni = M_PI;
  L.tilt_omni_azimuth = 0.0;
  for (std::size_t k = 0; k < t.beta.size(); ++k) {
    const double theta = std::acos(std::clamp(t.az[k], -1.0, 1.0));
    const double width = std::acos(std::clamp(t.beta[k], -1.0, 1.0));
    const double entry = std::max(theta - width, 0.0);
    if (entry < L.tilt_omni) {
      L.tilt_omni = entry;
      L.tilt_omni_azimuth = std::atan2(t.ay[k], t.ax[k]);
    }
  }
  // Maximum: kinks (the sphere meets an edge), then a grid refined by golden section.
  double best = -1.0, best_psi = 0.0;
  auto try_psi = [&](double psi) {
    const double d = tilt_at(t, psi);
    if (d > best) { best = d; best_psi = psi; }
    return d;
  };
  for (const auto& e : z0.edges) {
    const Vec3 a = z0.vertices.col(e[0]), d = z0.vertices.col(e[1]) - a;
    const double A = d.squaredNorm(), B = 2.0 * a.dot(d), C = a.squaredNorm() - fh * fh;
    const double disc = B * B - 4.0 * A * C;
    if (!(A > 0.0) || disc < 0.0) continue;
    for (double s : {(-B - std::sqrt(disc)) / (2.0 * A), (-B + std::sqrt(disc)) / (2.0 * A)}) {
      if (s < 0.0 || s > 1.0) continue;
      const Vec3 x = a + s * d;
      if (std::hypot(x.x(), x.y()) > 0.0) try_psi(std::atan2(x.y(), x.x()));
    }
  }
  // The other local maxima of delta_max(psi) (MODEL.md section 4: the curve is the
  // first entry into the caps {d : a . d > beta}): between kinks it follows one
  // cap's near boundary, which only rises toward the meridians tangent to the cap
  // (where the curve jumps up to the next cap: evaluate just past the tangency) or,
  // for a cap over the south pole, peaks on the meridian opposite its centre.
  for (std::size_t k = 0; k < t.beta.size(); ++k) {
    const double ah = std::hypot(t.ax[k], t.ay[k]);
    if (!(ah > 0.0)) continue;
    const double psi_a = std::atan2(t.ay[k], t.ax[k]);
    if (-t.az[k] > t.beta[k]) try_psi(psi_a + M_PI);
    const double sw = std::sqrt(std::max(0.0, 1.0 - t.beta[k] * t.beta[k]));
    if (sw > ah) continue;
    for (double sgn : {1.0, -1.0}) {
      const double g0 = std::asin(sgn * sw / ah);
      for (double psi : {psi_a - g0, psi_a - (M_PI - g0)})
        for (double eps : {-1e-9, 1e-9}) try_psi(psi + eps);
    }
  }
  grid = std::max(grid, 8);
  const double step = 2.0 * M_PI / grid;
  std::vector<std::pair<double, double>> samples;
  for (int j = 0; j < grid; ++j) {
    const double psi = -M_PI + j * step;
    samples.push_back({try_psi(psi), psi});
  }
  // A grid refined by golden section: a safety net under the candidates above.
  std::partial_sort(samples.begin(), samples.begin() + 2, samples.end(),
                    [](const auto& x, const auto& y) { return x.first > y.first; });
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int k = 0; k < 2; ++k) {
    double a = samples[static_cast<std::size_t>(k)].second - step, b = samples[static_cast<std::size_t>(k)].second + step;
    double x1 = b - g * (b - a), x2 = a + g * (b - a);
    double f1 = try_psi(x1), f2 = try_psi(x2);
    while (b - a > 1e-9) {
      if (f1 >= f2) { b = x2; x2 = x1; f2 = f1; x1 = b - g * (b - a); f1 = try_psi(x1); }
      else { a = x1; x1 = x2; f1 = f2; x2 = a + g * (b - a); f2 = try_psi(x2); }
    }
  }
  L.tilt_max = best;
  L.tilt_max_azimuth = std::remainder(best_psi, 2.0 * M_PI);
  L.roll_max = tilt_at(t, 0.5 * M_PI);
  L.roll_min = -tilt_at(t, -0.5 * M_PI);
  L.pitch_max = tilt_at(t, M_PI);
  L.pitch_min = -tilt_at(t, 0.0);
  return L;
}

}  // namespace gtmr
