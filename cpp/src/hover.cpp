#include "gtmr/hover.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "detail/box_slice.hpp"
#include "detail/exact_programs.hpp"
#include "detail/hover_decision.hpp"
#include "detail/invalid_argument.hpp"
#include "detail/option_table.hpp"
#include "gtmr/allocation.hpp"
#include "gtmr/interrupt.hpp"
#include "gtmr/zero_moment.hpp"

namespace gtmr {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

double polytope_scale(const Polytope& p) {
  return p.vertices.cols() > 0 ? std::max(p.vertices.cwiseAbs().maxCoeff(), 1e-300) : 1e-300;
}

// Working-rotor bounds of the shrunk slice S(t) = { u : t <= u_i <= u_max,i - t (working),
// u_i = 0 (failed), M u = 0 } (docs/model.md section 4.2).
void shrunk_bounds(const VecX& umax, double t, VecX& lo, VecX& hi) {
  const Eigen::Index n = umax.size();
  lo = VecX::Zero(n);
  hi = VecX::Zero(n);
  for (Eigen::Index i = 0; i < n; ++i)
    if (umax[i] > 0.0) {
      lo[i] = t;
      hi[i] = umax[i] - t;
    }
}

// max |F u| over the vertices of S(t) (-inf when empty), and the vertex.
double farthest_vertex_input(const Mat3X& F, const Mat3X& M, const VecX& lo, const VecX& hi, VecX& u) {
  double best = -kInf;
  detail::visit_slice_vertices(M, lo, hi, [&](const VecX& v) {
    const double d = (F * v).norm();
    if (d > best) {
      best = d;
      u = v;
    }
  });
  return best;
}

// The point u of the segment [near, far] with |F u| = f_h, given |F near| <= f_h
// (up to rounding); the end nearest to f_h when the segment does not reach it.
VecX hover_input_on_segment(const Mat3X& F, const VecX& near, const VecX& far, double fh) {
  const Vec3 a = F * near, d = F * (far - near);
  const double A = d.squaredNorm(), B = 2.0 * a.dot(d), C = a.squaredNorm() - fh * fh;
  if (C >= 0.0 || !(A > 0.0)) return near;
  // C < 0: exactly one root in s > 0 (the quadratic is convex and negative at 0).
  const double s = 2.0 * (-C) / (B + std::sqrt(std::max(B * B - 4.0 * A * C, 0.0)));
  return near + std::clamp(s, 0.0, 1.0) * (far - near);
}

// A margin within rounding of zero (kGeometryTolerance max u_max, degenerate slices) is zero.
double snapped_margin(double t, double umax_max) { return std::abs(t) <= kGeometryTolerance * umax_max ? 0.0 : t; }

// The far side of the margin (docs/model.md 4.2) for a force f0 + t f1 on t <= hi_t, with
// A, B, C the coefficients of |f0 + t f1|^2 - f_h^2 and q_hi its value at hi_t: the
// largest such t with |f0 + t f1| >= f_h, -inf when there is none.
double far_crossing(double A, double B, double C, double hi_t, double q_hi) {
  if (q_hi >= 0.0) return hi_t;
  if (A > 0.0) {  // below f_h at hi_t: the smaller root
    const double disc = std::max(B * B - 4.0 * A * C, 0.0);
    return B > 0.0 ? (-B - std::sqrt(disc)) / (2.0 * A) : 2.0 * C / (-B + std::sqrt(disc));
  }
  return B < 0.0 ? -C / B : -kInf;
}

}  // namespace

double hover_force(const Platform& p) { return p.mass * p.g; }

namespace {
// The inputs of the hover-force queries on Z0 (level hover, hover and cap volumes, tilt):
// a weight f_h = m g > 0 [N] and finite azimuths [rad].
const OptionLimit& hover_force_limit() {
  static const OptionLimit limit = detail::positive("hover_force", "N", "the weight m g the rotors carry");
  return limit;
}
const OptionLimit& azimuth_limit() {
  static const OptionLimit limit = detail::finite("psi", "rad", "azimuth of the tilt direction");
  return limit;
}
}  // namespace

bool level_hover(const Polytope& z0, double fh) {
  check(hover_force_limit(), fh);
  if (z0.dimension < 0) return false;
  return max_violation(z0, Vec3(0, 0, fh)) <= kGeometryTolerance * std::max(polytope_scale(z0), fh);
}

StaticHover static_hover(const Platform& p, const std::vector<int>& failed, bool certify) {
  const detail::Normalized q = detail::normalize(p, failed);
  StaticHover out = detail::static_hover(q.F, q.M, q.u_max, q.hover_force, certify);
  const double s = q.scales.input;
  out.margin *= s;
  out.lp_margin *= s;
  out.input *= s;
  return out;
}

namespace {
// The scaled-slice margin and its flag into `out` where they apply (docs/model.md 4.2).
bool apply_scaled_margin(const Mat3X& F, const Mat3X& M, const VecX& umax, double fh, const Polytope* z0,
                         StaticHover& out) {
  if (!detail::scaled_slices(M, umax)) return false;
  Polytope computed;  // only when the caller has no Z0 (a ?: of *z0 and a new one would copy *z0)
  if (z0 == nullptr) computed = detail::zero_moment_polytope(F, M, umax);
  double margin = 0.0;
  const bool applies = detail::scaled_slice_margin(z0 != nullptr ? *z0 : computed, F, M, umax, fh, margin);
  if (applies) {
    out.margin = margin;
    out.hoverable = detail::hover_flag(out.rank_M, margin, umax.maxCoeff());
  }
  return applies;
}

StaticHover certified_static_hover(const Mat3X& F, const Mat3X& M, const VecX& umax, double fh, bool certify) {
  StaticHover out = detail::static_hover_parametric(F, M, umax, fh);
  if (!certify) return out;
  // Certified: the exact LP at the returned attitude reaches the returned margin.
  const double tol = 1e-9 * umax.maxCoeff();
  auto certify_with_lp = [&](StaticHover& h) {
    double t = 0.0;
    VecX u;
    const bool solved = h.input.size() > 0 && detail::hover_lp(F, M, umax, fh * h.direction, t, u);
    h.lp_margin = solved ? t : kNaN;
    h.certified = solved && std::abs(t - h.margin) <= tol;
    if (h.certified) h.input = u;
  };
  certify_with_lp(out);
  if (out.certified || out.input.size() == 0) return out;
  StaticHover fallback = detail::static_hover_bisection(F, M, umax, fh);
  certify_with_lp(fallback);
  return fallback;
}
}  // namespace

StaticHover detail::static_hover(const Mat3X& F, const Mat3X& M, const VecX& umax, double fh, bool certify,
                                 const Polytope* z0) {
  StaticHover out = certified_static_hover(F, M, umax, fh, certify);
  apply_scaled_margin(F, M, umax, fh, z0, out);
  return out;
}

StaticHover detail::static_hover_margin(const Mat3X& F, const Mat3X& M, const VecX& umax, double fh, int rank_M,
                                        const Polytope* z0) {
  StaticHover out;
  out.rank_M = rank_M;
  return apply_scaled_margin(F, M, umax, fh, z0, out) ? out : static_hover_parametric(F, M, umax, fh);
}

StaticHover detail::static_hover_bisection(const Mat3X& F_raw, const Mat3X& M, const VecX& umax, double fh) {
  const int n = static_cast<int>(umax.size());
  StaticHover out;
  out.rank_M = detail::slice_system(M, VecX::Zero(n), umax).rank;
  double umax_max = 0.0, t_hi = kInf;
  for (int i = 0; i < n; ++i)
    if (umax[i] > 0.0) {
      umax_max = std::max(umax_max, umax[i]);
      t_hi = std::min(t_hi, 0.5 * umax[i]);
    }
  // Forces in the span of Z0, moments in the rank-decided rows (docs/model.md 8.2).
  const detail::ZeroMomentSubspaces sub = detail::zero_moment_subspaces(F_raw, M, umax);
  const Mat3X F = detail::in_span(sub, F_raw);
  if (umax_max == 0.0 || sub.Q.cols() == 0) {
    out.margin = -kInf;
    return out;
  }
  VecX lo, hi, u_near, u_far;
  // Some u in S(t) has |F u| = f_h iff min |F u| <= f_h <= max |F u| over S(t) (S(t) is convex).
  auto feasible = [&](double t) {
    shrunk_bounds(umax, t, lo, hi);
    if (!detail::nearest_force_input(F, sub.N, lo, hi, u_near) || (F * u_near).norm() > fh) return false;
    return farthest_vertex_input(F, M, lo, hi, u_far) >= fh;
  };
  // Below t = 0 the nearest force is 0 and the farthest grows like |t| when F Ker M != 0:
  // double the lower end until it is feasible.
  double a = -umax_max, b = t_hi;
  for (int k = 0; k < 64 && !feasible(a); ++k) a *= 2.0;
  if (!feasible(a)) {
    out.margin = -kInf;
    return out;
  }
  if (feasible(b)) {
    a = b;
  } else {
    while (b - a > 4e-16 * umax_max) {
      const double t = 0.5 * (a + b);
      if (t <= a || t >= b) break;
      (feasible(t) ? a : b) = t;
    }
    feasible(a);
  }
  out.margin = snapped_margin(a, umax_max);
  out.input = hover_input_on_segment(F, u_near, u_far, fh);
  const Vec3 f = F * out.input;
  if (f.norm() > 0.0) out.direction = f.normalized();
  out.hoverable = detail::hover_flag(out.rank_M, out.margin, umax_max);
  return out;
}

namespace {

// static_hover_parametric; with `decide`, only `hoverable` is wanted: the enumeration ends
// once t_far and t_near are certainly beyond twice the threshold (docs/model.md 5), and
// `margin` is then NaN. Otherwise the result is the full one, so the flag is the same
// either way.
// `sys` is the slice system of { 0 <= u <= u_max, M u = 0 }.
StaticHover parametric_hover(const Mat3X& F_raw, const Mat3X& M, const VecX& umax, double fh, bool decide,
                             const detail::SliceSystem& sys) {
  const int n = static_cast<int>(umax.size());
  double umax_max = 0.0, t_hi = kInf;
  int n_working = 0;
  for (int i = 0; i < n; ++i) {
    if (umax[i] > 0.0) {
      ++n_working;
      umax_max = std::max(umax_max, umax[i]);
      t_hi = std::min(t_hi, 0.5 * umax[i]);
    }
  }
  StaticHover out;
  // docs/model.md section 4.2: margin = min(t_far, t_near) where S(t) shrinks with t,
  // t_far = sup{t : max |F u| over S(t) >= f_h} and t_near = sup{t : min |F u| over S(t) <= f_h}.
  const double t_lo = -kInf;              // the bounds may widen without limit (docs/model.md 4.2)
  const double slack = 1e-12 * umax_max;  // rounding of the basic solutions
  constexpr double kFlat = 1e-12;         // |d u_B / d t| - 1 below this: the bound does not move with t
  constexpr double kRootGuard = 1e-12;    // relative: a quadratic this far below 0 has no root near

  // t_far, exactly: every vertex of S(t) is a basic solution, affine in t on the range
  // where it is feasible, so t_far is the largest t at which one of them has |F u| >= f_h:
  // one quadratic per basic solution and bound pattern.
  out.rank_M = sys.rank;
  const double threshold = kGeometryTolerance * umax_max;
  bool settled = false;  // decide: hoverable is certain
  double t_far = -kInf, t_vertex_near = -kInf;
  VecX u_far = VecX::Zero(n), u_vertex_near = VecX::Zero(n);
  using Forces = Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, detail::kMaxFree>;
  Forces G;
  // One pass over the basic solutions with forces Fs u; with `stop`, it ends once hoverable
  // is certain: t_far and a lower bound on t_near beyond twice the threshold, so that the
  // rounding of Fs (F itself, not yet projected onto the span of Z0) cannot matter.
  auto scan = [&](const Mat3X& Fs, bool stop) {
    t_far = -kInf;
    t_vertex_near = -kInf;
    detail::for_each_basis(sys, [&](const detail::SliceBasis& b) -> bool {
      const int r = b.r, m = b.m;
      // Plain arrays in the loop over bound patterns (it runs 2^m times per basis): input
      // indices, bounds, the columns of K and of the reduced forces G.
      int basic[3], nonbasic[detail::kMaxFree];
      double ub[3], un[detail::kMaxFree], K[detail::kMaxFree][3];
      Vec3 Gc[detail::kMaxFree];
      for (int j = 0; j < r; ++j) {
        basic[j] = sys.free[static_cast<std::size_t>(b.basic[static_cast<std::size_t>(j)])];
        ub[j] = umax[basic[j]];
      }
      Eigen::Matrix<double, 3, Eigen::Dynamic, 0, 3, 3> FB(3, r);
      for (int j = 0; j < r; ++j) FB.col(j) = Fs.col(basic[j]);
      G.resize(3, m);
      for (int j = 0; j < m; ++j) {
        nonbasic[j] = sys.free[static_cast<std::size_t>(b.nonbasic[static_cast<std::size_t>(j)])];
        un[j] = umax[nonbasic[j]];
        G.col(j) = Fs.col(nonbasic[j]);
      }
      G.noalias() -= FB * b.K;
      for (int j = 0; j < m; ++j) {
        Gc[j] = G.col(j);
        for (int i = 0; i < r; ++i) K[j][i] = b.K(i, j);
      }
      // Nonbasic inputs: u_N(t) = c0 + t c1 (at the lower bound: t; upper: u_max - t).
      double c0[detail::kMaxFree], c1[detail::kMaxFree], a0[3], a1[3];
      for (int j = 0; j < m; ++j) c0[j] = 0.0, c1[j] = 1.0;
      const detail::SmallVec a1_start = -(b.K * detail::FreeVec::Ones(m));
      for (int i = 0; i < r; ++i) a0[i] = b.x0[i], a1[i] = a1_start[i];  // u_B(t) = a0 + t a1
      Vec3 f0 = FB * b.x0, f1 = G * detail::FreeVec::Ones(m);            // F u(t) = f0 + t f1
      const unsigned long count = 1ul << m;
      for (unsigned long pattern = 0; pattern < count; ++pattern) {
        if (detail::gray_poll_due(pattern)) poll_interrupt(detail::gray_poll_work(pattern, count));
        if (pattern > 0) {
          const detail::GrayStep g = detail::gray_step(pattern);  // input j moves to the other bound
          const int j = g.bit;
          const bool to_upper = g.to_upper;
          const double dc0 = to_upper ? un[j] : -un[j], dc1 = to_upper ? -2.0 : 2.0;
          c0[j] += dc0;
          c1[j] += dc1;
          for (int i = 0; i < r; ++i) {
            a0[i] -= K[j][i] * dc0;
            a1[i] -= K[j][i] * dc1;
          }
          f0.noalias() += Gc[j] * dc0;
          f1.noalias() += Gc[j] * dc1;
        }
        // Where is the basic solution inside the shrunk bounds? Degenerate slices put
        // several bounds through the same t (often t = 0); rounding in a0, a1 must not
        // empty such a range, so the bounds get a slack at the rounding level.
        double lo_t = t_lo, hi_t = t_hi;
        // k t <= rhs narrows [lo_t, hi_t]; with |k| <= kFlat it holds for every t or none.
        auto narrow = [&](double k, double rhs) {
          if (k > kFlat)
            hi_t = std::min(hi_t, rhs / k);
          else if (k < -kFlat)
            lo_t = std::max(lo_t, rhs / k);
          else if (rhs < 0.0)
            hi_t = -kInf;
        };
        for (int j = 0; j < r && lo_t <= hi_t; ++j) {
          narrow(1.0 - a1[j], a0[j] + slack);          // t <= a0 + t a1
          narrow(1.0 + a1[j], ub[j] - a0[j] + slack);  // a0 + t a1 <= u_max - t
        }
        // A range ending before t_far - slack can raise neither t_far nor a t_vertex_near
        // that the end uses (only one >= t_far - slack is): the results are those of
        // visiting it.
        if (lo_t > hi_t || hi_t < t_far - slack) continue;
        const double A = f1.squaredNorm(), B = 2.0 * f0.dot(f1), C = f0.squaredNorm() - fh * fh;
        const double q_hi = (A * hi_t + B) * hi_t + C;  // |F u(hi_t)|^2 - f_h^2
        // Near side, from the same basic solutions: the largest t in range with |F u(t)| <= f_h.
        // Once it reaches t_far, min |F u| <= f_h holds at t_far (it rises with t) and no QP is needed.
        if (hi_t > t_vertex_near) {
          double t_in = -kInf;
          if (q_hi <= 0.0) {
            t_in = hi_t;
          } else if (A > 0.0) {  // inside between the roots: the larger one, if in range
            const double disc = B * B - 4.0 * A * C;
            if (disc >= 0.0) {
              const double root = B < 0.0 ? (-B + std::sqrt(disc)) / (2.0 * A) : 2.0 * C / (-B - std::sqrt(disc));
              if (root >= lo_t && root <= hi_t) t_in = root;
            }
          } else if (B > 0.0 && -C / B >= lo_t && -C / B <= hi_t) {
            t_in = -C / B;
          }
          if (t_in > t_vertex_near) {
            t_vertex_near = t_in;
            for (int j = 0; j < m; ++j) u_vertex_near[nonbasic[j]] = c0[j] + t_in * c1[j];
            for (int j = 0; j < r; ++j) u_vertex_near[basic[j]] = a0[j] + t_in * a1[j];
            settled = stop && t_far > 2.0 * threshold && t_vertex_near > 2.0 * threshold;
            if (settled) return false;
          }
        }
        if (hi_t <= t_far) continue;
        // Far side: the largest t in [lo_t, hi_t] with |f0 + t f1| >= f_h.
        if (q_hi < 0.0 && A > 0.0) {
          // Convex and below f_h^2 at both t0 = max(t_far, lo_t) and hi_t (by more than the
          // rounding of the root): below it in between, so no t_star beyond t_far.
          const double t0 = std::max(t_far, lo_t);
          if (t0 > -kInf) {
            const double at = A * t0 * t0, bt = B * t0;
            if (at + bt + C < -kRootGuard * (at + std::abs(bt) + std::abs(C))) continue;
          }
        }
        const double t_star = far_crossing(A, B, C, hi_t, q_hi);
        if (t_star < lo_t || t_star <= t_far) continue;
        t_far = t_star;
        for (int j = 0; j < m; ++j) u_far[nonbasic[j]] = c0[j] + t_star * c1[j];
        for (int j = 0; j < r; ++j) u_far[basic[j]] = a0[j] + t_star * a1[j];
        if (stop) {
          // lambda u_far lies in S(lambda t_far) for lambda in [0, 1] (M u = 0 is linear, the
          // bounds shrink with t), and |F lambda u_far| <= f_h for lambda = f_h / |F u_far|:
          // t_near >= lambda t_far (docs/model.md 5).
          const double lambda = std::min(1.0, fh / (f0 + t_star * f1).norm());
          settled = t_far > 2.0 * threshold && std::max(t_vertex_near, lambda * t_far) > 2.0 * threshold;
          if (settled) return false;
        }
      }
      return true;
    });
  };
  // Deciding: first with F as given, which settles most platforms without the subspaces.
  bool scanned = false;
  if (decide) {
    if (n_working == 0 || sys.rank != 3) return out;  // not hoverable whatever the margin
    // A working input that is 0 on all of Ker M (the slice has lo = 0) is below t in S(t)
    // for every t > 0: margin <= 0 (docs/model.md 5). Kernel rows below 1e-13 bound the
    // margin by 1e-13 (n - 3) max u_max, far below the threshold.
    if (detail::has_constant_input(sys, 1e-13)) return out;
    scan(F_raw, true);
    if (settled) {
      out.hoverable = true;  // rank 3, t_far and t_near above the threshold
      out.margin = kNaN;
      return out;
    }
    // Not hoverable when the basic solutions already end below half the threshold (the
    // reverse of the settling test, with the same room for rounding): margin <= t_far.
    if (t_far < 0.5 * threshold) return out;
    scanned = true;
  }
  // Forces in the span of Z0, moments in the rank-decided rows (docs/model.md 8.2).
  const detail::ZeroMomentSubspaces sub = detail::zero_moment_subspaces(F_raw, M, umax);
  const Mat3X F = detail::in_span(sub, F_raw);
  if (n_working == 0 || sub.Q.cols() == 0) {  // no zero-moment force at all
    out.margin = -kInf;
    out.rank_M = static_cast<int>(sub.N.rows());
    return out;
  }
  // A full pass with F itself (Z0 solid) was the one above.
  if (!scanned || sub.Q.cols() < 3) scan(F, false);
  if (!std::isfinite(t_far)) {  // no widening of the bounds reaches f_h: F Ker M = {0}
    out.margin = -kInf;
    return out;
  }
  t_far = snapped_margin(t_far, umax_max);
  for (int i = 0; i < n; ++i)
    if (umax[i] > 0.0) u_far[i] = std::clamp(u_far[i], t_far, umax[i] - t_far);

  // t_near: for t <= 0 the input u = 0 lies in S(t). Above, a vertex inside the ball at
  // some t >= t_far settles it (found in the pass above); otherwise the exact QP at t_far
  // (at the end of the slice, where rounding can empty S(t_far), u_far itself) gives the
  // nearest force, and when that is farther than f_h, t_near < t_far is the root of the
  // nondecreasing min |F u| over S(t), found by safeguarded regula falsi on exact QPs
  // (docs/model.md section 4.2).
  double margin = t_far;
  VecX u_near = VecX::Zero(n), lo, hi, u_t;
  if (t_far > 0.0) {
    shrunk_bounds(umax, t_far, lo, hi);
    double d_near = kInf;
    if (t_vertex_near >= t_far - slack) {  // in S(t_vertex_near), inside S(t_far) up to rounding
      u_near = u_vertex_near.cwiseMax(lo).cwiseMin(hi);
      d_near = (F * u_near).norm();
    }
    if (d_near > fh) {
      if (detail::nearest_force_input(F, sub.N, lo, hi, u_t))
        u_near = u_t;
      else
        u_near = u_far;
      d_near = std::min(d_near, (F * u_near).norm());
    }
    if (d_near > fh * (1.0 + 1e-14)) {
      double a = 0.0, b = t_far, ga = -fh, gb = d_near - fh;
      VecX u_a = VecX::Zero(n);
      int side = 0;
      for (int it = 0; it < 200 && b - a > 4e-16 * umax_max; ++it) {
        // Illinois regula falsi, with a bisection step when the bracket shrinks too slowly.
        double t = (it % 4 == 3) ? 0.5 * (a + b) : (a * gb - b * ga) / (gb - ga);
        if (!(t > a && t < b)) t = 0.5 * (a + b);
        shrunk_bounds(umax, t, lo, hi);
        if (!detail::nearest_force_input(F, sub.N, lo, hi, u_t)) {  // empty by rounding: beyond the slice
          b = t;
          continue;
        }
        const double g = (F * u_t).norm() - fh;
        if (g <= 0.0) {
          a = t, ga = g, u_a = u_t;
          if (side == -1) gb *= 0.5;
          side = -1;
          if (g == 0.0) break;
        } else {
          b = t, gb = g;
          if (side == 1) ga *= 0.5;
          side = 1;
        }
      }
      margin = a;
      u_near = u_a;
    }
  }
  // The hover input at the margin: on the segment from the nearest to the farthest input,
  // both in S(margin) (S(t_far) lies in S(margin)), where |F u| = f_h.
  out.input = hover_input_on_segment(F, u_near, u_far, fh);
  const Vec3 f = F * out.input;
  if (f.norm() > 0.0) out.direction = f.normalized();
  out.margin = margin;
  out.hoverable = detail::hover_flag(out.rank_M, margin, umax_max);
  return out;
}

}  // namespace

StaticHover detail::static_hover_parametric(const Mat3X& F, const Mat3X& M, const VecX& umax, double fh) {
  return parametric_hover(F, M, umax, fh, false, slice_system(M, VecX::Zero(umax.size()), umax));
}

bool detail::hover_flag(int rank_M, double margin, double umax_max) {
  return rank_M == 3 && margin > kGeometryTolerance * umax_max;
}

bool detail::scaled_slices(const Mat3X& M, const VecX& umax) {
  const Eigen::Index n = umax.size();
  if (n == 0) return false;
  const double a = umax[0];
  if (!(a > 0.0) || (umax.array() != a).any()) return false;  // a failed rotor or unequal limits
  return (M * VecX::Ones(n)).cwiseAbs().maxCoeff() <=
         1e-13 * static_cast<double>(n) * std::max(1.0, M.cwiseAbs().maxCoeff());  // 1_n in Ker M
}

bool detail::scaled_slice_margin(const Polytope& z0, const Mat3X& F, const Mat3X& M, const VecX& umax, double fh,
                                 double& margin) {
  if (z0.dimension != 3 || !scaled_slices(M, umax)) return false;
  const Eigen::Index n = umax.size();
  const double a = umax[0];
  // S(t) = t 1 + (1 - 2 t / a) S(0), so a vertex z of Z0 moves as z + t (F 1 - 2 z / a).
  const Vec3 g = F * VecX::Ones(n);
  const double t_hi = 0.5 * a;
  double t_far = -kInf;
  for (Eigen::Index k = 0; k < z0.vertices.cols(); ++k) {
    const Vec3 f0 = z0.vertices.col(k), f1 = g - (2.0 / a) * f0;
    const double A = f1.squaredNorm(), B = 2.0 * f0.dot(f1), C = f0.squaredNorm() - fh * fh;
    t_far = std::max(t_far, far_crossing(A, B, C, t_hi, (A * t_hi + B) * t_hi + C));
  }
  if (!(t_far > -kInf)) return false;
  t_far = snapped_margin(t_far, a);
  if (t_far > 0.0) {
    // t_near >= t_far when some point of Z0(t_far) is inside the ball: the image t_far F 1
    // of u = t_far 1, or a vertex. Otherwise the full computation decides.
    const double s = 1.0 - 2.0 * t_far / a, reach = fh * (1.0 + 1e-14);
    bool inside = (t_far * g).norm() <= reach;
    for (Eigen::Index k = 0; k < z0.vertices.cols() && !inside; ++k)
      inside = (t_far * g + s * Vec3(z0.vertices.col(k))).norm() <= reach;
    if (!inside) return false;
  }
  margin = t_far;
  return true;
}

bool detail::hoverable(const Mat3X& F, const Mat3X& M, const VecX& umax, double fh) {
  return hoverable(F, M, umax, fh, slice_system(M, VecX::Zero(umax.size()), umax));
}

bool detail::hoverable(const Mat3X& F, const Mat3X& M, const VecX& umax, double fh, const SliceSystem& slice) {
  return parametric_hover(F, M, umax, fh, true, slice).hoverable;
}

bool hover_lp(const Platform& p, const std::vector<int>& failed, const Vec3& force, double& t, VecX& u) {
  detail::check_finite_components(force, "force", "a finite force [N]");
  const detail::Normalized q = detail::normalize(p, failed);
  if (!detail::hover_lp(q.F, q.M, q.u_max, force / q.scales.force, t, u)) return false;
  t *= q.scales.input;
  u *= q.scales.input;
  return true;
}

bool detail::hover_equalities(const Mat3X& F, const Mat3X& M, const VecX& umax, const Vec3& force, MatX& E, VecX& e) {
  const Eigen::Index n = umax.size();
  if (n == 0 || umax.maxCoeff() <= 0.0) return false;  // no working rotor
  // The equalities in the subspaces of the rank decisions: N u = 0 and Q^T F u = Q^T force;
  // a force farther than the rank tolerance from the span of Z0 is unattainable.
  const detail::ZeroMomentSubspaces sub = detail::zero_moment_subspaces(F, M, umax);
  const MatX& Q = sub.Q;
  if ((force - Q * (Q.transpose() * force)).norm() > 1e-9 * std::max(1.0, force.norm())) return false;
  E.resize(sub.N.rows() + Q.cols(), n);
  E << sub.N, Q.transpose() * F;
  e = VecX::Zero(E.rows());
  e.tail(Q.cols()) = Q.transpose() * force;
  return true;
}

bool detail::hover_lp(const Mat3X& F, const Mat3X& M, const VecX& umax, const Vec3& force, double& t, VecX& u) {
  MatX E;
  VecX e;
  return detail::hover_equalities(F, M, umax, force, E, e) && detail::margin_lp(E, e, umax, t, u);
}

double hover_volume(const Polytope& z0, double fh) {
  check(hover_force_limit(), fh);
  return clipped_volume(z0, Vec3(0, 0, -1), -fh);
}

double cap_volume(const Polytope& z0, double fh) {
  check(hover_force_limit(), fh);
  if (z0.dimension < 3) return 0.0;
  return std::max(0.0, z0.volume - ball_intersection_volume(z0, fh));
}

namespace {

// Tangent meridians of two caps closer than this [rad] are one (rounding of their azimuths).
constexpr double kTangentMeridianTolerance = 1e-12;
// A maximum at a jump of the tilt curve is reported this far [rad] beside it (docs/model.md 4.4).
constexpr double kJumpSide = 1e-9;

// The facets that the sphere of radius f_h can cross, in the form used by the
// tilt computations (structure of arrays): a . d > beta is a violation, beta = b / f_h.
struct TiltFacets {
  bool level = false;
  std::vector<double> ax, ay, az, beta;
  // The azimuth-free parts of entry_tau's quadratic, once per facet.
  std::vector<double> a2, a0, c4;
};

TiltFacets tilt_facets(const Polytope& z0, double fh) {
  TiltFacets t;
  t.level = level_hover(z0, fh);  // throws unless fh > 0
  if (!t.level) return t;
  for (std::vector<double>* v : {&t.ax, &t.ay, &t.az, &t.beta, &t.a2, &t.a0, &t.c4})
    v->reserve(static_cast<std::size_t>(z0.A.rows()));
  for (Eigen::Index k = 0; k < z0.A.rows(); ++k) {
    const double beta = z0.b[k] / fh;
    if (beta >= 1.0) continue;  // never reached: a . d <= 1
    t.ax.push_back(z0.A(k, 0));
    t.ay.push_back(z0.A(k, 1));
    t.az.push_back(z0.A(k, 2));
    t.beta.push_back(std::max(beta, z0.A(k, 2)));  // level hover holds: absorb rounding at delta = 0
    const double q = t.az.back(), a2 = -(t.beta.back() + q), a0 = q - t.beta.back();
    t.a2.push_back(a2);
    t.a0.push_back(a0);
    t.c4.push_back(4.0 * a2 * a0);
  }
  return t;
}

// Smallest tau = tan(delta / 2) >= 0 where s sin(delta) + q cos(delta) > beta,
// given q <= beta; +inf when never. (With tau, the condition is the quadratic
// a2 tau^2 + 2 s tau + a0 > 0, a2 = -(beta + q), a0 = q - beta; c4 = 4 a2 a0.)
inline double entry_tau(double s, double a2, double a0, double c4) {
  const double a1 = 2.0 * s;
  const double D = a1 * a1 - c4;
  if (a2 > 0.0) return a1 >= 0.0 ? -2.0 * a0 / (a1 + std::sqrt(D)) : (-a1 + std::sqrt(D)) / (2.0 * a2);
  if (a1 > 0.0 && D > 0.0) return -2.0 * a0 / (a1 + std::sqrt(D));
  return kInf;
}

// delta_max(psi), the caps k with left_out(k) not counted (those only touched along psi).
template <class LeftOut>
double tilt_at(const TiltFacets& t, double psi, LeftOut left_out) {
  if (!t.level) return kNaN;
  const double c = std::cos(psi), sn = std::sin(psi);
  double tau = kInf;
  const std::size_t m = t.beta.size();
  for (std::size_t k = 0; k < m; ++k)
    if (!left_out(k)) tau = std::min(tau, entry_tau(t.ax[k] * c + t.ay[k] * sn, t.a2[k], t.a0[k], t.c4[k]));
  // + 0.0: a root at -0.0 is a tilt of +0 (the roll and pitch minima negate it).
  return std::isinf(tau) ? M_PI : 2.0 * std::atan(tau + 0.0);
}

double tilt_at(const TiltFacets& t, double psi) {
  return tilt_at(t, psi, [](std::size_t) { return false; });
}

}  // namespace

double tilt_limit(const Polytope& z0, double fh, double psi) {
  check(azimuth_limit(), psi);
  return tilt_at(tilt_facets(z0, fh), psi);
}

VecX tilt_curve(const Polytope& z0, double fh, const VecX& psi) {
  for (Eigen::Index i = 0; i < psi.size(); ++i)
    if (!accepts(azimuth_limit(), psi[i])) check(azimuth_limit(), psi[i], "psi[" + std::to_string(i) + "]");
  const TiltFacets t = tilt_facets(z0, fh);
  VecX out(psi.size());
  for (Eigen::Index i = 0; i < psi.size(); ++i) {
    poll_interrupt(t.beta.size() + 1);
    out[i] = tilt_at(t, psi[i]);
  }
  return out;
}

const OptionLimit& tilt_grid_limit() {
  static const OptionLimit limit = detail::integer_in("tilt_grid", 8, detail::kNoBound, "",
                                                      "azimuths sampled beside the exact candidates of tilt_max");
  return limit;
}

TiltLimits tilt_limits(const Polytope& z0, double fh, int grid) {
  check(tilt_grid_limit(), grid);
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
  // Maximum: over the azimuths where the curve can peak (docs/model.md 4.4), and a grid.
  double best = -1.0, best_psi = 0.0;
  bool at_jump = false;  // whether best is the limit at a tangent meridian
  auto consider = [&](double d, double psi, bool jump = false) {
    if (d > best) {
      best = d;
      best_psi = psi;
      at_jump = jump;
    }
  };
  auto try_psi = [&](double psi) {
    poll_interrupt(t.beta.size() + 1);
    consider(tilt_at(t, psi), psi);
  };
  // Kinks: the sphere meets an edge of Z0.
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
  // Between kinks the curve follows one cap's near boundary, which only rises toward the
  // meridians tangent to the cap (where the curve jumps) or, for a cap over the south pole,
  // peaks on the meridian opposite its centre. Along a tangent meridian the cap is touched,
  // not entered: the curve there leaves it out, its limit from beside the jump, exactly.
  thread_local std::vector<std::pair<double, int>> tangent;  // (azimuth in [-pi, pi], cap)
  tangent.clear();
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
        tangent.push_back({std::remainder(psi, 2.0 * M_PI), static_cast<int>(k)});
    }
  }
  // Caps tangent to one meridian within rounding are all touched along it: left out together.
  std::sort(tangent.begin(), tangent.end());
  thread_local std::vector<char> touched;
  touched.assign(t.beta.size(), 0);
  const std::size_t T = tangent.size();
  auto mark = [&](std::size_t i, char value) {
    auto near = [&](std::size_t j) {
      const double d = std::abs(tangent[i].first - tangent[j].first);
      return std::min(d, 2.0 * M_PI - d) <= kTangentMeridianTolerance;
    };
    touched[static_cast<std::size_t>(tangent[i].second)] = value;
    for (std::size_t s = 1; s < T && near((i + s) % T); ++s)
      touched[static_cast<std::size_t>(tangent[(i + s) % T].second)] = value;
    for (std::size_t s = 1; s < T && near((i + T - s) % T); ++s)
      touched[static_cast<std::size_t>(tangent[(i + T - s) % T].second)] = value;
  };
  for (std::size_t i = 0; i < T; ++i) {
    poll_interrupt(t.beta.size() + 1);
    mark(i, 1);
    const double psi = tangent[i].first;
    consider(tilt_at(t, psi, [&](std::size_t k) { return touched[k] != 0; }), psi, true);
    mark(i, 0);
  }
  // A grid of azimuths: a safety net under the candidates above.
  const double step = 2.0 * M_PI / grid;
  for (int j = 0; j < grid; ++j) try_psi(-M_PI + j * step);
  L.tilt_max = best;
  if (at_jump) {
    // The curve at the rounded tangent azimuth may take either side of the jump: report
    // the azimuth 1e-9 rad beside it on the side of the top, where the curve is tilt_max
    // within 1e-9 times its slope.
    const double below = tilt_at(t, best_psi - kJumpSide), above = tilt_at(t, best_psi + kJumpSide);
    best_psi += above >= below ? kJumpSide : -kJumpSide;
  }
  L.tilt_max_azimuth = std::remainder(best_psi, 2.0 * M_PI);
  L.roll_max = tilt_at(t, 0.5 * M_PI);
  L.roll_min = 0.0 - tilt_at(t, -0.5 * M_PI);  // 0 - x: no -0.0
  L.pitch_max = tilt_at(t, M_PI);
  L.pitch_min = 0.0 - tilt_at(t, 0.0);
  return L;
}

}  // namespace gtmr
