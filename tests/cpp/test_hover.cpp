#include <cmath>
#include <random>
#include <vector>

#include <catch2/catch.hpp>

#include "gtmr/allocation.hpp"
#include "gtmr/failure.hpp"
#include "gtmr/hover.hpp"
#include "gtmr/report.hpp"
#include "gtmr/zero_moment.hpp"

using namespace gtmr;

namespace {
Platform hexa(double a, double b, double kappa = 0.0, double arm = 1.0) {
  GtmrSpec s;
  s.alpha = a * M_PI / 180.0;
  s.beta = b * M_PI / 180.0;
  s.kappa = kappa;
  s.arm_length = arm;
  return make_gtmr(s);
}
double deg(double r) { return r * 180.0 / M_PI; }
}  // namespace

TEST_CASE("docs/model.md section 9: static metrics of the reference hexarotor") {
  const Platform p = hexa(35, 10);
  const Report r = analyze(p);
  CHECK(r.hover_force == Approx(3.0).epsilon(1e-14));
  CHECK(r.z0_volume == Approx(5.516206).epsilon(0).margin(5e-7));
  CHECK(r.max_force == Approx(4.840244).epsilon(0).margin(5e-7));
  CHECK(r.hover_volume == Approx(1.356533).epsilon(0).margin(5e-7));
  CHECK(r.cap_volume == Approx(1.5013).epsilon(0).margin(5e-5));
  CHECK(deg(r.tilt_max) == Approx(20.1349).epsilon(0).margin(5e-5));
  CHECK(deg(r.tilt_omni) == Approx(13.1431).epsilon(0).margin(5e-5));
  CHECK(deg(r.roll_max) == Approx(13.1431).epsilon(0).margin(5e-5));
  CHECK(deg(r.roll_min) == Approx(-19.5705).epsilon(0).margin(5e-5));
  CHECK(r.level_hover);
  CHECK(r.hoverable);
  CHECK(r.z0_volume / r.force_volume <= 1.0);
}

TEST_CASE("z0 share at alpha 34, beta 10") {
  const Report r = analyze(hexa(34, 10), ReportOptions{{}, 0, false, 0, 72, false, {"z0_volume", "force_volume"}});
  CHECK(std::round(1e4 * r.z0_volume / r.force_volume) == 6916);
}

TEST_CASE("level hover and the tilt curve's domain against thesis (3.9)-(3.10)") {
  // 1_n is in Ker M for the even-n GTMR, so the largest level zero-moment force is the
  // all-u_max input's e3^T F 1 u_max = n cos(alpha) cos(beta) (c_f = u_max = 1): written out
  // here, not read from Z0; f_h = n c_f u_max / TWR (docs/model.md section 4).
  int level = 0, not_level = 0;
  for (int n : {4, 6, 8})
    for (double twr : {1.5, 2.0, 3.0})
      for (double a : {10.0, 35.0, 55.0, 59.0, 60.0, 70.0})
        for (double b : {-20.0, 0.0, 10.0}) {
          GtmrSpec s;
          s.n = n;
          s.alpha = a * M_PI / 180.0;
          s.beta = b * M_PI / 180.0;
          s.kappa = 0.02;
          s.thrust_to_weight = twr;
          const Platform p = make_gtmr(s);
          const double fh = n / twr;
          const double top = n * std::cos(s.alpha) * std::cos(s.beta);
          INFO("n " << n << " TWR " << twr << " alpha " << a << " beta " << b);
          CHECK(hover_force(p) == Approx(fh).epsilon(1e-14));
          if (std::abs(top - fh) < 1e-9 * fh) continue;  // on the boundary rounding decides either way
          const Polytope z0 = zero_moment_polytope(p);
          CHECK(level_hover(z0, fh) == (top > fh));
          CHECK(std::isnan(tilt_limit(z0, fh, 0.3)) == (top < fh));
          ++(top > fh ? level : not_level);
        }
  CHECK(level > 20);  // both outcomes are exercised
  CHECK(not_level > 20);
}

TEST_CASE("planar hexarotor: hoverable, not after any single failure") {
  const Platform p = hexa(0, 0, 0.016, 0.25);
  CHECK(static_hover(p).hoverable);
  for (int i = 0; i < 6; ++i) CHECK_FALSE(static_hover(p, {i}).hoverable);
  CHECK_FALSE(robust_to_failures(p, 1));
}

TEST_CASE("tilted hexarotor with drag: robust to one failure") {
  const Platform p = hexa(33, 2, 0.016, 0.25);
  CHECK(robust_to_failures(p, 1));
  const FailureCase c = analyze_failure(p, {2});
  CHECK(c.rank_M == 3);
  CHECK(c.hoverable);
  CHECK(c.hover_margin == Approx(0.000814333749).epsilon(0).margin(1e-9));  // numpy brute force (tests/python)
}

TEST_CASE("single failures of a symmetric hexarotor have one margin (degenerate slices)") {
  // Many singular bases and bounds meeting at t = 0: rounding must not lose the optimum.
  const Platform p = hexa(50, 0, 0.064);
  const double m2 = static_hover(p, {2}).margin;
  CHECK(m2 == Approx(-0.0023353255531892714).epsilon(0).margin(1e-9));  // numpy brute force (tests/python)
  for (int i = 0; i < 6; ++i) CHECK(static_hover(p, {i}).margin == Approx(m2).epsilon(0).margin(1e-12));
}

TEST_CASE("static hover margin is certified by the exact LP") {
  const Platform p = hexa(35, 10);
  const StaticHover s = static_hover(p, {}, true);
  REQUIRE(s.certified);
  CHECK(s.margin == Approx(0.380196497728866).epsilon(0).margin(1e-9));  // numpy brute force (tests/python)
  CHECK(s.lp_margin == Approx(s.margin).epsilon(0).margin(1e-9));
  CHECK((moment_matrix(p) * s.input).norm() < 1e-9);
}

TEST_CASE("the high thrust-to-weight margin is limited by the smallest force") {
  GtmrSpec s;
  s.alpha = 0.6;
  s.beta = 0.17;
  s.thrust_to_weight = 10.0;
  const Platform p = make_gtmr(s);
  const StaticHover h = static_hover(p, {}, true);
  REQUIRE(h.certified);
  CHECK(h.margin == Approx(0.122934967665084).epsilon(0).margin(1e-9));  // numpy brute force (tests/python)
  CHECK(h.lp_margin == Approx(h.margin).epsilon(0).margin(1e-9));
  // All rotors at the margin t give at least |F 1| t: so t <= f_h / |F 1|.
  CHECK(h.margin <= hover_force(p) / (force_matrix(p) * VecX::Ones(6)).norm() + 1e-12);
}

namespace {
// An irregular platform of n rotors: positions in a box (or, `on_arms`, on arms around the
// centre at perturbed angles and lengths), random tilts, spins, coefficients and bounds,
// thrust-to-weight from [1.5, 8].
Platform random_platform(std::mt19937& rng, int n, bool on_arms) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Platform p;
  for (int i = 0; i < n; ++i) {
    Rotor r;
    const double x = unit(rng), y = unit(rng), z = unit(rng);
    const double angle = 2 * M_PI * (i + 0.6 * x - 0.3) / n, arm = 0.6 + 0.8 * y;
    r.position = on_arms ? Vec3(arm * std::cos(angle), arm * std::sin(angle), 0.2 * z - 0.1)
                         : Vec3(2 * x - 1, 2 * y - 1, 0.4 * z - 0.2);
    const double tilt = 0.7 * unit(rng), azimuth = 2 * M_PI * unit(rng);
    r.axis = Vec3(std::sin(tilt) * std::cos(azimuth), std::sin(tilt) * std::sin(azimuth), std::cos(tilt));
    r.spin = unit(rng) < 0.5 ? 1 : -1;
    r.c_f = 0.5 + unit(rng);
    r.kappa = 0.1 * unit(rng);
    r.u_max = 0.5 + 1.5 * unit(rng);
    p.rotors.push_back(r);
  }
  p.mass = max_total_thrust(p) / ((1.5 + 6.5 * unit(rng)) * p.g);
  return p;
}
}  // namespace

TEST_CASE("the parametric margin equals the bisection over exact queries on irregular platforms") {
  // Two computations of docs/model.md 4.2 that share only the definition: quadratic roots per
  // basic solution plus regula falsi on QPs, against bisection on t deciding
  // min |F u| <= f_h <= max |F u| over S(t) from scratch at every step.
  std::mt19937 rng(20261215);
  int positive = 0, negative = 0;
  for (int k = 0; k < 40; ++k) {
    const int n = 6 + k % 3;
    const Platform p = random_platform(rng, n, false);
    const std::vector<int> failed = k % 4 == 3 ? std::vector<int>{k % n} : std::vector<int>{};
    const detail::Normalized q = detail::normalize(p, failed);
    const StaticHover a = detail::static_hover_parametric(q.F, q.M, q.u_max, q.hover_force);
    const StaticHover b = detail::static_hover_bisection(q.F, q.M, q.u_max, q.hover_force);
    if (std::isinf(b.margin)) {
      CHECK(a.margin == b.margin);
      continue;
    }
    CHECK(a.margin == Approx(b.margin).epsilon(0).margin(1e-9));
    CHECK(a.hoverable == b.hoverable);
    CHECK(detail::hoverable(q.F, q.M, q.u_max, q.hover_force) == a.hoverable);  // the early-ending test
    (a.margin > 0 ? positive : negative) += 1;
    const StaticHover c = static_hover(p, failed, true);
    CHECK(c.certified);
    CHECK(c.margin == Approx(a.margin * q.scales.input).epsilon(0).margin(1e-12));
  }
  CHECK(positive > 5);
  CHECK(negative > 5);
}

TEST_CASE("robust_to_failures equals the full margin of every failure set (the early-ending test)") {
  std::mt19937 rng(20261222);
  int robust = 0, fragile = 0;
  for (int k = 0; k < 40; ++k) {
    const Platform p = random_platform(rng, 6 + k % 4, true);
    for (int size : {1, 2}) {
      bool all = true;
      for (const auto& s : failure_sets(static_cast<int>(p.rotors.size()), size))
        all = all && static_hover(p, s).hoverable;
      CHECK(robust_to_failures(p, size) == all);
      (all ? robust : fragile) += 1;
    }
  }
  CHECK(robust > 5);
  CHECK(fragile > 5);
}

TEST_CASE("robust_to_failures with rotors already failed and with failures that lower rank M") {
  // The failure sets' slice systems come from the full platform's (docs/model.md 5); here
  // the full platform has a rotor off already, or losing a rotor leaves moments in a plane.
  std::mt19937 rng(2026122203);
  int compared = 0, rank_drops = 0, robust = 0;
  auto check = [&](const Platform& p, const std::vector<int>& off) {
    const int n = static_cast<int>(p.rotors.size());
    const detail::Normalized q = detail::normalize(p, off);
    for (int size : {1, 2}) {
      bool all = true;
      for (auto s : failure_sets(n, size)) {
        s.insert(s.end(), off.begin(), off.end());
        const detail::Normalized f = detail::normalize(p, s);
        if (detail::ranks(f.F, f.M, f.u_max).M < 3) ++rank_drops;
        all = all && static_hover(p, s).hoverable;
      }
      CHECK(detail::robust_to_failures(q, size) == all);
      ++compared;
      robust += all;
    }
  };
  for (int k = 0; k < 24; ++k) {
    Platform p = random_platform(rng, 6 + k % 4, true);
    Platform light = p;
    light.mass /= 3.0;  // more thrust to spare: some stay robust
    check(light, {k % 3});
    // Every rotor but the first vertical and drag-free: their moments (y, -x, 0) c_f lie
    // in a plane, and a set failing the first rotor has rank M = 2.
    for (std::size_t i = 1; i < p.rotors.size(); ++i) {
      p.rotors[i].axis = Vec3(0.0, 0.0, 1.0);
      p.rotors[i].kappa = 0.0;
    }
    check(p, {});
  }
  CHECK(compared == 2 * 2 * 24);
  CHECK(rank_drops > 100);
  CHECK(robust > 3);
}

TEST_CASE("robust_to_failures where a failure pins another input to 0 (drag-free GTMRs, paired rotors)") {
  // Without drag, Ker M of a GTMR hexarotor is span(e_i + e_(i+3)): a failure forces the
  // opposite rotor to 0 and the margin to 0, which the robustness test decides from the
  // kernel alone. Compared with every failure set's full margin, also on irregular
  // hexarotors with three such pairs and on GTMRs with drag (no pinning).
  std::mt19937 rng(2026122202);
  int pinned = 0, compared = 0;
  auto check = [&](const Platform& p) {
    for (int size : {1, 2}) {
      bool all = true;
      for (const auto& s : failure_sets(static_cast<int>(p.rotors.size()), size)) {
        const StaticHover h = static_hover(p, s);
        all = all && h.hoverable;
        if (std::abs(h.margin) <= 1e-12) ++pinned;
      }
      CHECK(robust_to_failures(p, size) == all);
      ++compared;
    }
  };
  for (int n : {6, 8})
    for (double alpha : {-40.0, -15.0, 0.0, 20.0, 35.0})
      for (double beta : {-30.0, 0.0, 10.0})
        for (double kappa : {0.0, 0.01}) {
          GtmrSpec spec;
          spec.n = n;
          spec.alpha = alpha * M_PI / 180;
          spec.beta = beta * M_PI / 180;
          spec.kappa = kappa;
          check(make_gtmr(spec));
        }
  for (int k = 0; k < 20; ++k) {
    // Rotor i + 3 opposite rotor i with the same axis and thrust coefficient, no drag: Ker M
    // is u_i = u_(i+3) as for the GTMR, on otherwise random geometry.
    Platform p = random_platform(rng, 6, true);
    for (int i = 0; i < 3; ++i) {
      Rotor& a = p.rotors[static_cast<std::size_t>(i)];
      Rotor& b = p.rotors[static_cast<std::size_t>(i + 3)];
      b.position = -a.position;
      b.axis = a.axis;
      b.c_f = a.c_f;
      a.kappa = b.kappa = 0.0;
    }
    check(p);
  }
  CHECK(compared == 2 * (60 + 20));
  CHECK(pinned > 50);
}

TEST_CASE("level-hover moments: the wrench slice f = f_h e3 equals the enumeration's hull") {
  std::mt19937 rng(2026122201);
  int compared = 0;
  for (int k = 0; k < 80; ++k) {
    const Platform p = random_platform(rng, 6 + k % 4, true);
    const detail::Normalized q = detail::normalize(p);
    const Polytope z0 = detail::zero_moment_polytope(q.F, q.M, q.u_max);
    if (!level_hover(z0, q.hover_force)) continue;
    Polytope slice;
    if (!detail::wrench_slice(q.M, q.F, q.u_max, Vec3(0.0, 0.0, q.hover_force), slice)) continue;
    const Polytope hull = detail::level_hover_moments_enumerated(q);
    ++compared;
    CHECK(slice.volume == Approx(hull.volume).epsilon(1e-10));
    REQUIRE(slice.vertices.cols() == hull.vertices.cols());
    for (Eigen::Index i = 0; i < slice.vertices.cols(); ++i) {
      double nearest = 1e300;
      for (Eigen::Index j = 0; j < hull.vertices.cols(); ++j)
        nearest = std::min(nearest, (slice.vertices.col(i) - hull.vertices.col(j)).norm());
      CHECK(nearest <= 1e-10);
    }
    // Same half-spaces: every vertex of one inside the other.
    CHECK((slice.A * hull.vertices - slice.b.replicate(1, hull.vertices.cols())).maxCoeff() <= 1e-10);
  }
  CHECK(compared > 15);
}

TEST_CASE("no zero-moment force at all: the margin is -inf and Z0 the origin") {
  // Tangential axes (alpha = 90) of a quadrotor with drag: rank M = 3 leaves the one kernel
  // direction 1_4, whose force sums the tangents to 0 (F Ker M = {0}); rounding must not
  // make a solid Z0 of it.
  GtmrSpec s;
  s.n = 4;
  s.alpha = M_PI / 2;
  s.beta = 0.6;
  s.kappa = 0.02;
  const Platform p = make_gtmr(s);
  CHECK(std::isinf(static_hover(p).margin));
  CHECK(static_hover(p).margin < 0);
  const Polytope z0 = zero_moment_polytope(p);
  CHECK(z0.dimension == 0);
  CHECK(z0.vertices.cols() == 1);
  CHECK(z0.vertices.norm() == 0.0);
}

TEST_CASE("the margin from Z0 when the slices are scaled copies equals the full computation") {
  // docs/model.md 4.2: with one u_max and 1_n in Ker M, S(t) = t 1 + (1 - 2t/u_max) S(0). On
  // GTMRs of every even n, with and without drag, and on irregular platforms of mirrored
  // rotor pairs (p, z, spin) and (-p, z, -spin), whose moments cancel pairwise.
  std::mt19937 rng(2026122204);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int compared = 0, positive = 0, declined = 0;
  auto check = [&](const Platform& p) {
    const detail::Normalized q = detail::normalize(p);
    const Polytope z0 = detail::zero_moment_polytope(q.F, q.M, q.u_max);
    const StaticHover full = detail::static_hover_parametric(q.F, q.M, q.u_max, q.hover_force);
    double margin = std::nan("");
    if (!detail::scaled_slice_margin(z0, q.F, q.M, q.u_max, q.hover_force, margin)) {
      ++declined;
      return;
    }
    CHECK(margin == Approx(full.margin).epsilon(0).margin(1e-11));
    ++compared;
    positive += margin > 0.0;
  };
  for (int n : {4, 6, 8, 10})
    for (int k = 0; k < 16; ++k) {
      GtmrSpec s;
      s.n = n;
      s.alpha = (unit(rng) - 0.5) * 2.6;
      s.beta = (unit(rng) - 0.5) * 2.6;
      s.kappa = k % 2 ? 0.02 : 0.0;
      s.thrust_to_weight = 1.2 + 1.6 * unit(rng);
      check(make_gtmr(s));
    }
  for (int k = 0; k < 60; ++k) {
    Platform p = random_platform(rng, 3 + k % 3, true);
    const std::size_t half = p.rotors.size();
    for (std::size_t i = 0; i < half; ++i) {
      Rotor r = p.rotors[i];
      r.position = -r.position;
      r.spin = -r.spin;
      p.rotors.push_back(r);
    }
    for (Rotor& r : p.rotors) r.u_max = p.rotors[0].u_max;
    p.mass = max_total_thrust(p) / ((1.2 + 1.6 * unit(rng)) * p.g);
    check(p);
  }
  INFO("compared " << compared << ", positive " << positive << ", declined " << declined);
  CHECK(compared > 70);
  CHECK(positive > 30);
  CHECK(compared - positive > 10);
  CHECK(declined > 0);
  // Not applicable: unequal limits, moments that do not cancel, a failed rotor.
  Platform uneven = hexa(30, 10);
  uneven.rotors[0].u_max *= 1.5;
  Platform tilted_one = hexa(30, 10);
  tilted_one.rotors[0].axis = Vec3(0.3, 0.0, 1.0).normalized();
  for (const detail::Normalized& q :
       {detail::normalize(uneven), detail::normalize(tilted_one), detail::normalize(hexa(30, 10), {2})}) {
    double margin = 7.0;
    CHECK_FALSE(detail::scaled_slice_margin(detail::zero_moment_polytope(q.F, q.M, q.u_max), q.F, q.M, q.u_max,
                                            q.hover_force, margin));
    CHECK(margin == 7.0);
  }
}
