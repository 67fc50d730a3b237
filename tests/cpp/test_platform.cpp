#include <cmath>
#include <stdexcept>

#include <catch2/catch.hpp>

#include "gtmr/allocation.hpp"
#include "gtmr/platform.hpp"
#include "gtmr/zonotope.hpp"

using namespace gtmr;

namespace {
Platform hexa(double alpha_deg, double beta_deg, double kappa = 0.0, double arm = 1.0) {
  GtmrSpec s;
  s.n = 6;
  s.alpha = alpha_deg * M_PI / 180.0;
  s.beta = beta_deg * M_PI / 180.0;
  s.kappa = kappa;
  s.arm_length = arm;
  return make_gtmr(s);
}
}  // namespace

TEST_CASE("docs/model.md section 9: force zonotope volume of the reference hexarotor") {
  const Platform p = hexa(35, 10);
  const Mat3X F = force_matrix(p);
  CHECK(zonotope_volume(F) == Approx(7.885639253311726).epsilon(1e-12));
}

TEST_CASE("planar hexarotor: rank F = 1, zero volume, no exception") {
  const Allocation a = allocation(hexa(0, 0));
  CHECK(a.rank_F == 1);
  CHECK(zonotope_volume(a.F) == 0.0);
  CHECK(zonotope3(a.F).dimension == 1);
}

TEST_CASE("beta = 0 star hexarotor volume is 12 sqrt(3) cos(alpha) sin(alpha)^2") {
  for (double a : {10.0, 30.0, 54.7356103172453, 80.0}) {
    const double r = a * M_PI / 180.0;
    CHECK(zonotope_volume(force_matrix(hexa(a, 0))) ==
          Approx(12.0 * std::sqrt(3.0) * std::cos(r) * std::sin(r) * std::sin(r)).epsilon(1e-12));
  }
}

TEST_CASE("1_n is in Ker M for every even-n GTMR with n >= 4, M B = 0, T orthogonal") {
  // n = 2 is the exception: the drag moments of the two rotors do not cancel when beta != 0.
  for (int n : {4, 6, 8, 12}) {
    GtmrSpec s;
    s.n = n;
    s.alpha = 0.4;
    s.beta = -0.3;
    s.kappa = 0.02;
    s.arm_length = 0.3;
    const Allocation a = allocation(make_gtmr(s));
    CHECK((a.M * VecX::Ones(n)).norm() < 1e-14);
    CHECK((a.M * a.B).norm() < 1e-12);
    CHECK((a.T.transpose() * a.T - MatX::Identity(n, n)).norm() < 1e-12);
  }
}

TEST_CASE("echelon kernel basis has the identity on top (thesis (3.6))") {
  const Allocation a = allocation(hexa(34, 10, 0.016, 0.25));
  const MatX E = echelon_kernel_basis(a.M);
  REQUIRE(E.cols() == 3);
  CHECK((E.topRows(3) - MatX::Identity(3, 3)).norm() < 1e-12);
  CHECK((a.M * E).norm() < 1e-12);
}

TEST_CASE("closed-form zonotope facets and vertices agree with the volume") {
  const Mat3X F = force_matrix(hexa(35, 10));
  const Zonotope3 z = zonotope3(F);
  CHECK(z.dimension == 3);
  CHECK(z.vertices.cols() == 32);  // 2 (1 + C(5,1) + C(5,2)) for 6 generators in general position
  CHECK(z.A.rows() == 30);
  // Every vertex satisfies every facet inequality, tightly on at least 3.
  for (Eigen::Index v = 0; v < z.vertices.cols(); ++v) {
    const VecX s = z.A * z.vertices.col(v) - z.b;
    CHECK(s.maxCoeff() < 1e-12);
    CHECK((s.array().abs() < 1e-12).count() >= 3);
  }
}

TEST_CASE("bad input throws std::invalid_argument naming the field") {
  GtmrSpec s;
  s.n = 0;
  CHECK_THROWS_AS(make_gtmr(s), std::invalid_argument);
  s.n = 6;
  s.alpha = std::nan("");
  CHECK_THROWS_WITH(make_gtmr(s), Catch::Contains("alpha"));
  s.alpha = 0.1;
  s.u_max = 0.0;
  CHECK_THROWS_WITH(make_gtmr(s), Catch::Contains("u_max"));
  s.u_max = 1.0;
  s.thrust_to_weight = 5e-324;  // the mass would overflow: the message is about the ratio
  CHECK_THROWS_WITH(make_gtmr(s), Catch::StartsWith("thrust_to_weight = 5e-324: expected"));
  Platform p = hexa(20, 5);
  p.rotors[2].axis = Vec3::Zero();
  CHECK_THROWS_WITH(validate(p), Catch::Contains("rotor 3 axis"));
  p = hexa(20, 5);
  p.mass = -1.0;
  CHECK_THROWS_WITH(validate(p), Catch::Contains("mass"));
  p = hexa(20, 5);
  p.inertia(0, 1) = 0.5;
  CHECK_THROWS_WITH(validate(p), Catch::Contains("inertia"));
  p = hexa(20, 5);
  p.inertia = -Mat3::Identity();
  CHECK_THROWS_WITH(validate(p), Catch::Contains("positive definite"));
}

TEST_CASE("one default inertia: Platform, GtmrSpec and the GTMR generator agree (docs/model.md section 8.1)") {
  const Mat3 expected = Eigen::Vector3d(0.029, 0.029, 0.055).asDiagonal();
  REQUIRE(default_inertia() == expected);
  REQUIRE(Platform{}.inertia == expected);
  REQUIRE(GtmrSpec{}.inertia == expected);
  REQUIRE(make_gtmr(GtmrSpec{}).inertia == expected);
}
