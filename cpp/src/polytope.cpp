// Queries on a convex 3-D polytope (polytope.hpp): scaling, containment, clipping by a
// half-space and its volume, the radial function.
#include "gtmr/polytope.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "detail/invalid_argument.hpp"
#include "detail/polygon_clip.hpp"
#include "detail/polytope_build.hpp"

namespace gtmr {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

Polytope scaled(const Polytope& poly, double factor) {
  Polytope out = poly;
  out.vertices *= factor;
  out.b *= factor;
  out.volume *= factor * factor * factor;
  return out;
}

double max_violation(const Polytope& poly, const Vec3& x) {
  if (poly.dimension < 0) return std::numeric_limits<double>::infinity();
  return (poly.A * x - poly.b).maxCoeff();
}

bool contains(const Polytope& poly, const Vec3& x, double abs_tol) {
  // Finite points, directions and offsets: a NaN would give a meaningless answer, not an error.
  detail::check_finite_components(x, "x");
  if (std::isnan(abs_tol)) detail::invalid("tol", "nan", "a number");
  return max_violation(poly, x) <= abs_tol;
}

Polytope clip(const Polytope& poly, const Vec3& a, double b) {
  detail::check_finite_components(a, "a");
  detail::check_finite(b, "b");
  std::vector<Vec3> kept;
  const Eigen::Index V = poly.vertices.cols();
  VecX s(V);
  for (Eigen::Index i = 0; i < V; ++i) {
    s[i] = a.dot(poly.vertices.col(i)) - b;
    if (s[i] <= 0.0) kept.push_back(poly.vertices.col(i));
  }
  for (const auto& e : poly.edges) {
    const double si = s[e[0]], sj = s[e[1]];
    if ((si < 0.0 && sj > 0.0) || (si > 0.0 && sj < 0.0)) {
      const Vec3 vi = poly.vertices.col(e[0]), vj = poly.vertices.col(e[1]);
      kept.push_back(vi + (vj - vi) * (si / (si - sj)));
    }
  }
  Mat3X pts(3, static_cast<Eigen::Index>(kept.size()));
  for (std::size_t i = 0; i < kept.size(); ++i) pts.col(static_cast<Eigen::Index>(i)) = kept[i];
  return convex_hull(pts);
}

double polygon_area(const std::vector<Vec3>& polygon, const Vec3& normal) {
  Vec3 sum = Vec3::Zero();
  for (std::size_t k = 0; k < polygon.size(); ++k) sum += polygon[k].cross(polygon[(k + 1) % polygon.size()]);
  return 0.5 * normal.dot(sum);
}

double clipped_volume(const Polytope& poly, const Vec3& a_in, double b_in) {
  detail::check_finite_components(a_in, "a");
  detail::check_finite(b_in, "b");
  if (poly.dimension < 3) return 0.0;
  const double norm = a_in.norm();
  if (!(norm > 0.0)) return b_in >= 0.0 ? poly.volume : 0.0;
  const Vec3 a = a_in / norm;
  const double b = b_in / norm;
  const VecX s = poly.vertices.transpose() * a;
  if (s.maxCoeff() <= b) return poly.volume;  // the plane misses the polytope
  if (s.minCoeff() >= b) return 0.0;
  // Cone the clipped facets from a point of the cut face (its own cone adds no volume):
  // inside the polytope, so every cone height is at most the polytope's width across
  // that facet, which keeps thin polytopes well-conditioned.
  Vec3 x0 = Vec3::Zero();
  int crossings = 0;
  for (const auto& e : poly.edges) {
    const double si = s[e[0]] - b, sj = s[e[1]] - b;
    if ((si < 0.0) == (sj < 0.0)) continue;
    const Vec3 vi = poly.vertices.col(e[0]), vj = poly.vertices.col(e[1]);
    x0 += vi + (vj - vi) * (si / (si - sj));
    ++crossings;
  }
  x0 /= std::max(crossings, 1);
  x0 -= (a.dot(x0) - b) * a;  // exactly on the plane
  double vol = 0.0;
  thread_local std::vector<Vec3> facet, clipped;  // kept from one call to the next
  thread_local std::vector<double> side;
  const auto point = [](const Vec3& x) -> const Vec3& { return x; };
  const auto cut = [](const Vec3& p, const Vec3& q, double t, bool) -> Vec3 { return p + (q - p) * t; };
  for (std::size_t k = 0; k < poly.facets.size(); ++k) {
    detail::facet_points(poly, k, facet);
    const std::vector<Vec3>& q = detail::clip_convex_polygon(facet, a, b, side, clipped, point, cut) ? clipped : facet;
    if (q.size() < 3) continue;
    const Vec3 ak = poly.A.row(static_cast<Eigen::Index>(k)).transpose();
    vol += (poly.b[static_cast<Eigen::Index>(k)] - ak.dot(x0)) * polygon_area(q, ak) / 3.0;
  }
  return std::max(vol, 0.0);
}

double radial_function(const Polytope& poly, const Vec3& d) {
  detail::check_finite_components(d, "direction");
  if (poly.dimension < 0) return kNaN;
  const double scale = poly.vertices.cwiseAbs().maxCoeff();
  const double tol = kGeometryTolerance * std::max(scale, 1e-300);
  if (poly.b.minCoeff() < -tol) return kNaN;
  double s = std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < poly.A.rows(); ++k) {
    const double ad = poly.A.row(k).dot(d);
    if (ad > 0.0) s = std::min(s, std::max(poly.b[k], 0.0) / ad);
  }
  return s;
}

}  // namespace gtmr
