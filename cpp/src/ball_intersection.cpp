// The exact volume of a convex polytope intersected with a ball about the origin
// (polytope.hpp, docs/model.md section 4.3): cones from the origin over the facets, each
// facet's integral of min(1, r/|x|)^3 in closed form, one term per edge.
#include "gtmr/polytope.hpp"

#include <algorithm>
#include <cmath>

#include "detail/invalid_argument.hpp"
#include "detail/polytope_build.hpp"

namespace gtmr {

namespace {
using Vec2 = Eigen::Vector2d;
}  // namespace

namespace {

// Integral of min(1, r/|x|)^3 over the triangle (foot, A, B) of a plane at
// distance H from the origin, signed by the triangle's orientation; A and B are
// in plane coordinates centred at the foot of the perpendicular. The primitives
// take the coordinate s along the edge (the polar angle is atan2(s, d)) and write
// asin(H sin(theta) / c) as an atan2, which stays accurate where its argument
// nears 1 (foot close to the edge's line, far vertices): the asin there loses
// half the digits.
double edge_term(const Vec2& A, const Vec2& B, double H, double r) {
  Vec2 t = B - A;
  const double L = t.norm();
  if (!(L > 0.0)) return 0.0;
  t /= L;
  const double sA = A.dot(t), sB = B.dot(t);
  const Vec2 q = A - sA * t;
  const double d = q.norm();
  if (!(d > 1e-14 * (A.norm() + B.norm()))) return 0.0;
  const double sigma = (q.x() * t.y() - q.y() * t.x()) > 0.0 ? 1.0 : -1.0;
  const double c_sq = H * H + d * d;
  auto angle = [&](double s) { return std::atan2(s, d); };
  auto asin_term = [&](double s) { return std::atan2(H * s, d * std::sqrt(s * s + c_sq)) / H; };
  double value;
  if (r <= H) {
    auto phi = [&](double s) { return r * r * r * (angle(s) / H - asin_term(s)); };
    value = phi(sB) - phi(sA);
  } else {
    const double rho0_sq = r * r - H * H;
    const double c = std::sqrt(c_sq);
    // The disk |x| <= r meets the edge's line where s = +-s_c.
    const double s_c = c < r ? std::sqrt((r - c) * (r + c)) : 0.0;
    auto inner = [&](double s) { return 0.5 * d * s; };
    auto outer = [&](double s) { return (0.5 * rho0_sq + r * r) * angle(s) - r * r * r * asin_term(s); };
    auto phi = [&](double s) {
      if (std::abs(s) <= s_c) return inner(s);
      const double edge = s > 0.0 ? s_c : -s_c;
      return inner(edge) + outer(s) - outer(edge);
    };
    value = phi(sB) - phi(sA);
  }
  return sigma * value;
}

}  // namespace

double ball_intersection_volume(const Polytope& poly, double r) {
  if (!(r >= 0.0)) detail::invalid("radius", detail::number_text(r), "a number >= 0 (inf: the whole polytope)");
  if (poly.dimension < 3 || r == 0.0) return 0.0;
  if (std::isinf(r)) return poly.volume;
  const double scale = poly.vertices.cwiseAbs().maxCoeff();
  double vol = 0.0;
  thread_local std::vector<Vec3> pts;
  for (std::size_t k = 0; k < poly.facets.size(); ++k) {
    const Vec3 a = poly.A.row(static_cast<Eigen::Index>(k)).transpose();
    const double h = poly.b[static_cast<Eigen::Index>(k)];
    if (std::abs(h) <= 1e-13 * scale) continue;  // facet through the origin: a flat cone
    const Vec3 foot = h * a;
    const Vec3 e1 = a.unitOrthogonal(), e2 = a.cross(e1);
    detail::facet_points(poly, k, pts);
    double integral = 0.0;
    for (std::size_t j = 0; j < pts.size(); ++j) {
      const Vec3 p = pts[j] - foot, q = pts[(j + 1) % pts.size()] - foot;
      integral += edge_term(Vec2(p.dot(e1), p.dot(e2)), Vec2(q.dot(e1), q.dot(e2)), std::abs(h), r);
    }
    vol += h * integral / 3.0;
  }
  return std::min(std::max(vol, 0.0), poly.volume);
}

}  // namespace gtmr
