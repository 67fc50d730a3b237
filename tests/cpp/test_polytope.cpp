#include <cmath>
#include <random>
#include <stdexcept>

#include <catch2/catch.hpp>

#include "gtmr/allocation.hpp"
#include "gtmr/polytope.hpp"

using namespace gtmr;

namespace {
Mat3X cube_points(double lo, double hi) {
  Mat3X P(3, 8);
  int k = 0;
  for (double x : {lo, hi})
    for (double y : {lo, hi})
      for (double z : {lo, hi}) P.col(k++) = Vec3(x, y, z);
  return P;
}
}  // namespace

TEST_CASE("cube: V-, H-representation, edges, volume") {
  const Polytope c = convex_hull(cube_points(-1, 1));
  CHECK(c.dimension == 3);
  CHECK(c.vertices.cols() == 8);
  CHECK(c.A.rows() == 6);  // coplanar hull triangles merge into square facets
  CHECK(c.edges.size() == 12);
  CHECK(c.volume == Approx(8.0).epsilon(1e-14));
  for (const auto& f : c.facets) CHECK(f.size() == 4);
  CHECK(radial_function(c, Vec3(1, 0, 0)) == Approx(1.0));
  CHECK(radial_function(c, Vec3(1, 1, 1)) == Approx(1.0));
  CHECK(contains(c, Vec3(0.99, -0.99, 0.5), 0.0));
  CHECK_FALSE(contains(c, Vec3(1.01, 0, 0), 1e-9));
}

TEST_CASE("volume alone equals the hull's volume, 0 for flat sets") {
  CHECK(convex_hull_volume(cube_points(-1, 1)) == Approx(8.0).epsilon(1e-14));
  Mat3X P = Mat3X::Random(3, 25);
  CHECK(convex_hull_volume(P) == convex_hull(P).volume);
  P.row(2) = 2.0 * P.row(0) - P.row(1);  // coplanar
  CHECK(convex_hull_volume(P) == 0.0);
  CHECK(convex_hull_volume(Mat3X(3, 0)) == 0.0);
  Mat3X bad = cube_points(0, 1);
  bad(1, 3) = std::nan("");
  CHECK_THROWS_AS(convex_hull_volume(bad), std::invalid_argument);
}

TEST_CASE("points inside facets and on edges are not vertices") {
  Mat3X P(3, 8 + 3);
  P.leftCols(8) = cube_points(0, 1);
  P.col(8) = Vec3(0.5, 0.5, 1.0);   // facet interior
  P.col(9) = Vec3(0.5, 0.0, 0.0);   // edge midpoint
  P.col(10) = Vec3(0.3, 0.4, 0.6);  // interior
  const Polytope c = convex_hull(P);
  CHECK(c.vertices.cols() == 8);
  CHECK(c.A.rows() == 6);
  CHECK(c.volume == Approx(1.0).epsilon(1e-14));
}

TEST_CASE("clip and clipped volume") {
  const Polytope c = convex_hull(cube_points(0, 2));
  CHECK(clipped_volume(c, Vec3(0, 0, 1), 0.5) == Approx(2.0));
  CHECK(clipped_volume(c, Vec3(0, 0, -1), -1.5) == Approx(2.0));  // z >= 1.5
  CHECK(clipped_volume(c, Vec3(1, 1, 1), 3.0) == Approx(4.0));    // half of the cube by symmetry
  const Polytope half = clip(c, Vec3(1, 1, 1), 3.0);
  CHECK(half.volume == Approx(4.0));
  CHECK(half.vertices.cols() == 10);  // 4 kept corners and the 6 corners of the hexagonal cut
  CHECK(clipped_volume(c, Vec3(0, 0, 1), -1.0) == 0.0);
  CHECK(clipped_volume(c, Vec3(0, 0, 1), 5.0) == Approx(8.0));
}

TEST_CASE("ball intersection: closed form against known volumes") {
  const Polytope c = convex_hull(cube_points(-1, 1));
  CHECK(ball_intersection_volume(c, 0.5) == Approx(4.0 / 3.0 * M_PI * 0.125).epsilon(1e-13));
  CHECK(ball_intersection_volume(c, 2.0) == Approx(8.0).epsilon(1e-13));
  const Polytope corner = convex_hull(cube_points(0, 1));  // origin at a vertex: an eighth of the ball
  CHECK(ball_intersection_volume(corner, 0.7) == Approx(M_PI * 0.343 / 6.0).epsilon(1e-13));
}

TEST_CASE("degenerate inputs give flat polytopes, never a crash") {
  Mat3X one(3, 1);
  one << 1, 2, 3;
  CHECK(convex_hull(one).dimension == 0);
  CHECK(convex_hull(Mat3X(3, 0)).dimension == -1);
  Mat3X line(3, 4);
  line << 0, 1, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3;
  const Polytope seg = convex_hull(line);
  CHECK(seg.dimension == 1);
  CHECK(seg.vertices.cols() == 2);
  CHECK(seg.volume == 0.0);
  Mat3X plane(3, 5);
  plane << 0, 1, 1, 0, 0.5, 0, 0, 1, 1, 0.5, 2, 2, 2, 2, 2;
  const Polytope sq = convex_hull(plane);
  CHECK(sq.dimension == 2);
  CHECK(sq.vertices.cols() == 4);
  CHECK(sq.volume == 0.0);
  CHECK(contains(sq, Vec3(0.5, 0.5, 2.0), 1e-12));
  CHECK_FALSE(contains(sq, Vec3(0.5, 0.5, 2.1), 1e-12));
  CHECK(radial_function(sq, Vec3(0, 0, 1)) != radial_function(sq, Vec3(0, 0, 1)));  // origin outside: NaN
  // Nearly flat within the tolerance: flat.
  plane(2, 4) = 2.0 + 1e-13;
  CHECK(convex_hull(plane).dimension == 2);
  Mat3X bad(3, 1);
  bad << 0, NAN, 0;
  CHECK_THROWS_AS(convex_hull(bad), std::invalid_argument);
}

TEST_CASE("numerically_nonzero equals numerical_rank > 0, also near the rank tolerance") {
  // The Frobenius-norm shortcut decides only where it is certain; between its bounds the
  // SVD decides. Matrices of rank 1 to 3 scaled across the threshold 1e-10 * scale.
  std::mt19937 rng(2026122203);
  std::normal_distribution<double> normal(0.0, 1.0);
  int positive = 0, zero = 0;
  for (int k = 0; k < 400; ++k) {
    const int rows = 1 + k % 6, cols = 1 + (k / 6) % 8, rank = 1 + k % 3;
    MatX A = MatX::Zero(rows, cols);
    for (int r = 0; r < rank; ++r) {
      VecX x(rows), y(cols);
      for (auto& v : x) v = normal(rng);
      for (auto& v : y) v = normal(rng);
      A += x * y.transpose();
    }
    A *= std::pow(10.0, -11.0 + 2.0 * (k % 40) / 39.0) / A.norm();  // |A|_F from 1e-11 to 1e-9
    for (double scale : {0.0, 1.0}) {
      const bool expected = numerical_rank(A, kRankTolerance, scale) > 0;
      CHECK(numerically_nonzero(A, kRankTolerance, scale) == expected);
      (expected ? positive : zero) += 1;
    }
  }
  CHECK(numerically_nonzero(MatX::Zero(3, 6), kRankTolerance, 1.0) == false);
  CHECK(positive > 100);
  CHECK(zero > 100);
}
