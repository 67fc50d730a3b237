#include "gtmr/zero_moment.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>

#include "detail/box_slice.hpp"
#include "detail/h_representation.hpp"
#include "gtmr/allocation.hpp"
#include "gtmr/interrupt.hpp"
#include "gtmr/zonotope.hpp"

namespace gtmr {

void for_each_slice_vertex(const MatX& M, const VecX& lo, const VecX& hi,
                           const std::function<void(const VecX&)>& visit) {
  detail::visit_slice_vertices(M, lo, hi, visit);
}

detail::ZeroMomentSubspaces detail::zero_moment_subspaces(const Mat3X& F, const Mat3X& M, const VecX& u_max) {
  const VecX working = (u_max.array() > 0.0).cast<double>();
  const MatX Mw = M * working.asDiagonal(), Fw = F * working.asDiagonal();
  const RowSpace& moments = row_space_view(Mw, kRankTolerance, 1.0);
  ZeroMomentSubspaces s{moments.basis, {}};
  // Ker Mw holds the failed rotors' directions too; Fw maps them to 0.
  const RowSpace& span = row_space_view(Fw * kernel_of(moments), kRankTolerance, 1.0);  // ends `moments`
  s.Q = span.U.leftCols(span.rank);
  return s;
}

Mat3X detail::in_span(const ZeroMomentSubspaces& s, const Mat3X& F) {
  if (s.Q.cols() == 3) return F;  // every direction: nothing to remove (and no rounding added)
  return s.Q * (s.Q.transpose() * F);
}

Mat3X detail::zero_moment_points(const Mat3X& F_raw, const Mat3X& M, const VecX& u_max) {
  const VecX lo = VecX::Zero(u_max.size());
  const Mat3X F = in_span(zero_moment_subspaces(F_raw, M, u_max), F_raw);
  if (!numerically_nonzero(M * u_max.asDiagonal(), kRankTolerance, 1.0)) {
    // No moment at all: Z0 is the force zonotope.
    return zonotope3(F * u_max.asDiagonal()).vertices;
  }
  std::vector<Vec3> pts;
  detail::visit_slice_vertices(M, lo, u_max, [&](const VecX& u) { pts.push_back(F * u); });
  Mat3X out(3, static_cast<Eigen::Index>(pts.size()));
  for (std::size_t i = 0; i < pts.size(); ++i) out.col(static_cast<Eigen::Index>(i)) = pts[i];
  return out;
}

Mat3X zero_moment_points(const Platform& p, const std::vector<int>& failed) {
  const detail::Normalized q = detail::normalize(p, failed);
  return detail::zero_moment_points(q.F, q.M, q.u_max) * q.scales.force;
}

namespace {

// A monotone stand-in for atan2(y, x) in (-2, 2] (the same order, starting at -pi, signed
// zeros included) without the transcendental: the facet loops only need the order.
double pseudo_angle(double y, double x) {
  const double l1 = std::abs(x) + std::abs(y);
  if (!(l1 > 0.0)) return 0.0;
  const double r = x / l1;
  return std::signbit(y) ? r - 1.0 : 1.0 - r;
}

// Z0 when the zero-moment slice is 3-dimensional and F maps it one-to-one
// (n - rank M = 3 working inputs beyond the rank, the common hexarotor case).
// Then Z0 = F S is an affine image of the slice S: the vertices of Z0 are the
// images of the vertices of S, and its facets the images of the facets of S,
// which are the faces u_i = lo_i or u_i = hi_i of the box that meet S in a
// polygon. The incidences come from the enumeration itself, so no hull is
// needed. Returns false when the case does not apply.
bool solid_slice_image(const Mat3X& F, const Mat3X& M, const VecX& lo, const VecX& hi, Polytope& out) {
  const detail::SliceSystem sys = detail::slice_system(M, lo, hi);
  const int nf = static_cast<int>(sys.free.size());
  if (sys.empty || nf - sys.rank != 3) return false;
  // Kernel of the free constraints, and F on it.
  MatX K(nf, 3);
  if (sys.rank > 0) {
    const Eigen::HouseholderQR<MatX> qr(MatX(sys.N.transpose()));
    K = (qr.householderQ() * MatX::Identity(nf, nf)).rightCols(3);
  } else {
    K = MatX::Identity(nf, 3);
  }
  Mat3X Ffree(3, nf);
  for (int j = 0; j < nf; ++j) Ffree.col(j) = F.col(sys.free[static_cast<std::size_t>(j)]);
  const Mat3 Fk = Ffree * K;
  const double fscale = Ffree.cwiseAbs().maxCoeff();
  if (!(std::abs(Fk.determinant()) > 1e-9 * fscale * fscale * fscale)) return false;

  // Vertices of the slice, deduplicated in input space: vertex k is verts[k n .. k n + n).
  double width = 0.0;
  for (int i : sys.free) width = std::max(width, hi[i] - lo[i]);
  const double tol = 1e-10 * width;
  const Eigen::Index n = lo.size();
  thread_local std::vector<double> verts;
  verts.clear();
  VecX u;
  detail::slice_vertices(sys, lo, hi, u, [&](const VecX& x) {
    for (std::size_t v = 0; v < verts.size(); v += static_cast<std::size_t>(n)) {
      Eigen::Index i = 0;  // the first input farther than tol ends the comparison
      while (i < n && std::abs(verts[v + static_cast<std::size_t>(i)] - x[i]) <= tol) ++i;
      if (i == n) return;
    }
    verts.insert(verts.end(), x.data(), x.data() + n);
  });
  const int V = static_cast<int>(verts.size() / static_cast<std::size_t>(n));
  if (V < 4) return false;
  auto input = [&](int k, int i) { return verts[static_cast<std::size_t>(k * n + i)]; };
  std::vector<Vec3> f(static_cast<std::size_t>(V));
  for (int k = 0; k < V; ++k) {
    u = Eigen::Map<const VecX>(verts.data() + static_cast<std::size_t>(k * n), n);
    f[static_cast<std::size_t>(k)] = F * u;  // the product of a VecX, as before (same rounding)
  }

  // u_i varies along g_i . f on the slice (u = u0 + K Fk^-1 (f - f0)): the normals.
  const MatX G = K * Fk.inverse();  // nf x 3
  detail::HalfSpaces hrep;
  std::vector<std::vector<int>> facets;
  hrep.reserve(2 * static_cast<std::size_t>(nf));  // at most one facet per box face
  facets.reserve(2 * static_cast<std::size_t>(nf));
  double volume = 0.0, surface = 0.0;
  Vec3 closure = Vec3::Zero();
  // Buffers for one box face at a time, kept by the thread from one call to the next.
  thread_local std::vector<int> on;
  thread_local std::vector<std::pair<double, int>> by_angle;
  thread_local std::vector<Vec3> poly;
  for (int j = 0; j < nf; ++j) {
    const int i = sys.free[static_cast<std::size_t>(j)];
    for (int side : {-1, 1}) {
      const double bound = side < 0 ? lo[i] : hi[i];
      on.clear();
      for (int k = 0; k < V; ++k)
        if (std::abs(input(k, i) - bound) <= tol) on.push_back(k);
      if (on.size() < 3) continue;
      Vec3 a = side * G.row(j).transpose();
      if (!(a.norm() > 0.0)) continue;
      a.normalize();
      // Order the facet's vertices counter-clockwise about the outward normal.
      Vec3 c = Vec3::Zero();
      for (int k : on) c += f[static_cast<std::size_t>(k)];
      c /= static_cast<double>(on.size());
      const Vec3 e1 = a.unitOrthogonal(), e2 = a.cross(e1);
      by_angle.clear();
      for (int k : on) {
        const Vec3 d = f[static_cast<std::size_t>(k)] - c;
        by_angle.push_back({pseudo_angle(d.dot(e2), d.dot(e1)), k});
      }
      std::sort(by_angle.begin(), by_angle.end());
      for (std::size_t q = 0; q < on.size(); ++q) on[q] = by_angle[q].second;
      poly.clear();
      double b = -std::numeric_limits<double>::infinity();
      for (int k : on) {
        poly.push_back(f[static_cast<std::size_t>(k)]);
        b = std::max(b, a.dot(f[static_cast<std::size_t>(k)]));
      }
      const double area = polygon_area(poly, a);
      if (!(area > 1e-12 * fscale * fscale * width * width)) continue;  // the box face only touches the slice
      if (hrep.contains(a, b, 1e-10 * fscale * width)) continue;  // two box faces on one facet (degenerate slices)
      hrep.add(a, b);
      facets.push_back(on);
      volume += b * area / 3.0;  // cones from the origin
      closure += area * a;
      surface += area;
    }
  }
  // A closed surface has sum_k area_k a_k = 0; degenerate slices can give overlapping
  // pieces of one facet instead (then the hull decides).
  if (!(closure.norm() <= 1e-9 * surface)) return false;
  // Vertices and edges in the numbering of the polytope.
  std::vector<int> index(static_cast<std::size_t>(V), -1);
  std::vector<Vec3> corners;
  corners.reserve(static_cast<std::size_t>(V));
  for (auto& facet : facets)
    for (int& k : facet) {
      if (index[static_cast<std::size_t>(k)] < 0) {
        index[static_cast<std::size_t>(k)] = static_cast<int>(corners.size());
        corners.push_back(f[static_cast<std::size_t>(k)]);
      }
      k = index[static_cast<std::size_t>(k)];
    }
  if (static_cast<int>(corners.size()) != V || facets.size() < 4) return false;  // inconsistent: use the hull
  out = Polytope{};
  out.dimension = 3;
  out.volume = std::abs(volume);
  out.vertices.resize(3, V);
  for (int k = 0; k < V; ++k) out.vertices.col(k) = corners[static_cast<std::size_t>(k)];
  hrep.write(out.A, out.b);
  out.facets = std::move(facets);
  out.edges = detail::facet_edges(out.facets);
  // Euler's formula guards the incidences; otherwise fall back to the hull.
  return V - static_cast<int>(out.edges.size()) + static_cast<int>(out.facets.size()) == 2;
}

}  // namespace

Polytope detail::zero_moment_polytope(const Mat3X& F, const Mat3X& M, const VecX& u_max) {
  // Six working rotors: the slice's image (no hull) is cheaper than the 12 facet planes.
  const auto working = (u_max.array() > 0.0).count();
  Polytope z0;
  if (working > 6 && wrench_slice(F, M, u_max, Vec3::Zero(), z0)) return z0;
  return zero_moment_polytope_enumerated(F, M, u_max);
}

Polytope detail::zero_moment_polytope_enumerated(const Mat3X& F, const Mat3X& M, const VecX& u_max) {
  const VecX lo = VecX::Zero(u_max.size());
  Polytope z0;
  if (numerically_nonzero(M * u_max.asDiagonal(), kRankTolerance, 1.0) && solid_slice_image(F, M, lo, u_max, z0))
    return z0;
  const Mat3X points = zero_moment_points(F, M, u_max);
  // All zero-moment forces exactly 0 (F Ker M = {0}): the point {0}, not a hull of rounding.
  if (points.cols() > 0 && points.cwiseAbs().maxCoeff() == 0.0) return convex_hull(points.leftCols(1));
  return convex_hull(points);
}

Polytope zero_moment_polytope(const Platform& p, const std::vector<int>& failed) {
  const detail::Normalized q = detail::normalize(p, failed);
  return scaled(detail::zero_moment_polytope(q.F, q.M, q.u_max), q.scales.force);
}

Polytope zero_moment_polytope_enumerated(const Platform& p, const std::vector<int>& failed) {
  const detail::Normalized q = detail::normalize(p, failed);
  return scaled(detail::zero_moment_polytope_enumerated(q.F, q.M, q.u_max), q.scales.force);
}

namespace {

// The thesis's points F w_S (3 x 2^k) of a normalized platform; false when 1_n is not in Ker M.
// If asked for, `clipped`: whether some subset sum left the box by more than rounding (1e-13
// relative) and was scaled back; otherwise the points are, to 1e-13, the subset sums of the
// `generators` F c_j: a zonotope.
bool thesis_points(const detail::Normalized& q, Mat3X& pts, bool* clipped = nullptr, Mat3X* generators = nullptr) {
  const Mat3X& F = q.F;
  const Mat3X& M = q.M;
  const VecX& umax = q.u_max;
  const int n = static_cast<int>(umax.size());
  if ((M * VecX::Ones(n)).cwiseAbs().maxCoeff() > 1e-9 * n) return false;  // 1_n not in Ker M
  const MatX E = echelon_kernel_basis(M, kRankTolerance, 1.0);
  std::vector<VecX> cols;
  for (Eigen::Index j = 0; j < E.cols(); ++j) {
    VecX c = E.col(j).array() - E.col(j).minCoeff();
    const double ratio = c.cwiseQuotient(umax).maxCoeff();
    if (!(ratio > 1e-12)) continue;
    cols.push_back(c / ratio);
  }
  const int k = static_cast<int>(cols.size());
  if (k > 20) return false;  // 2^k subset sums: beyond any platform the construction was meant for
  pts.resize(3, 1l << k);
  bool scaled_back = false;
  VecX w(n);  // one buffer for the 2^k subset sums
  for (long s = 0; s < (1l << k); ++s) {
    poll_interrupt(static_cast<std::size_t>(k));
    w.setZero();
    for (int j = 0; j < k; ++j)
      if (s & (1l << j)) w += cols[static_cast<std::size_t>(j)];
    const double ratio = w.cwiseQuotient(umax).maxCoeff();
    if (ratio > 1.0) w /= ratio;
    scaled_back = scaled_back || ratio > 1.0 + 1e-13;
    pts.col(s) = F * w;
  }
  if (clipped != nullptr) *clipped = scaled_back;
  if (generators != nullptr) {
    generators->resize(3, k);
    for (int j = 0; j < k; ++j) generators->col(j) = F * cols[static_cast<std::size_t>(j)];
  }
  return true;
}

}  // namespace

Polytope detail::zero_moment_polytope_thesis(const Normalized& q) {
  Mat3X pts;
  return thesis_points(q, pts) ? convex_hull(pts) : Polytope{};
}

double detail::zero_moment_volume_thesis(const Normalized& q) {
  Mat3X pts, generators;
  bool clipped = false;
  if (!thesis_points(q, pts, &clipped, &generators)) return std::numeric_limits<double>::quiet_NaN();
  if (clipped) return convex_hull_volume(pts);
  // The hull of the subset sums is the zonotope of the generators: its volume in closed
  // form (docs/model.md 3.1, 3.3), flat exactly when the hull would be.
  return affine_dimension(pts) < 3 ? 0.0 : zonotope_volume(generators);
}

Polytope zero_moment_polytope_thesis(const Platform& p) {
  const detail::Normalized q = detail::normalize(p);
  const Polytope z = detail::zero_moment_polytope_thesis(q);
  return z.dimension < 0 ? z : scaled(z, q.scales.force);
}

double zero_moment_volume_thesis(const Platform& p) {
  const detail::Normalized q = detail::normalize(p);
  const double f = q.scales.force;
  return detail::zero_moment_volume_thesis(q) * f * f * f;
}

}  // namespace gtmr
