// The exact volume of a convex polytope intersected with a ball about the origin
// (polytope.hpp, docs/model.md section 4.3): cones from the origin over the facets, each
// facet's integral of min(1, r/|x|)^3 in closed form, one term per edge.
#include "gtmr/polytope.hpp"

#include <algorithm>
#include <cmath>

#include "detail/polytope_build.hpp"

namespace gtmr {

namespace {
using Vec2 = Eigen::Vector2d;
}  // namespace

namespace {

// Integral of min(1, r/|x|)^3 over the triangle (foot, A, B) of a plane at
// distance H from the origin, signed by the triangle's orientation; A and B are
// in plane coordinates centred at the foot of the perpendicular.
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
  const double c = std::sqrt(H * H + d * d);
  auto asin_term = [&](double th) { return std::asin(H * std::sin(th) / c) / H; };
  auto outer = [&](double th, double rho0_sq) { return (0.5 * rho0_sq + r * r) * th - r * r * r * asin_term(th); };
  double value;
  if (r <= H) {
    auto phi = [&](double th) { return r * r * r * (th / H - asin_term(th)); };
    value = phi(std::atan2(sB, d)) - phi(std::atan2(sA, d));
  } else {
    const double rho0_sq = r * r - H * H;
    const double rho0 = std::sqrt(rho0_sq);
    const double thc = d < rho0 ? std::acos(d / rho0) : 0.0;
    auto inner = [&](double th) { return 0.5 * d * d * std::tan(th); };
    auto phi = [&](double th) {
      if (std::abs(th) <= thc) return inner(th);
      const double edge = th > 0.0 ? thc : -thc;
      return inner(edge) + outer(th, rho0_sq) - outer(edge, rho0_sq);
    };
    value = phi(std::atan2(sB, d)) - phi(std::atan2(sA, d));
  }
  return sigma * value;
}

}  // namespace

double ball_intersection_volume(const Polytope& poly, double r) {
  if (poly.dimension < 3 || !(r > 0.0)) return 0.0;
  if (std::isinf(r)) return poly.volume;
  const double scale = poly.vertices.cwiseAbs().maxCoeff();
  double vol = 0.0;
  for (std::size_t k = 0; k < poly.facets.size(); ++k) {
    const Vec3 a = poly.A.row(static_cast<Eigen::Index>(k)).transpose();
    const double h = poly.b[static_cast<Eigen::Index>(k)];
    if (std::abs(h) <= 1e-13 * scale) continue;  // facet through the origin: a flat cone
    const Vec3 foot = h * a;
    const Vec3 e1 = a.unitOrthogonal(), e2 = a.cross(e1);
    const std::vector<Vec3> pts = detail::facet_points(poly, k);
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
