// A 3-D slice of the wrench zonotope W U in closed form (docs/model.md 3.2, "The
// wrench-slice construction"): Z0 is the slice m = 0, the level-hover moments the slice
// f = f_h e3 (docs/model.md 14). Facets from 5-subsets of the generators, vertices from the
// 3-faces inside each facet, no convex hull. Below, the slice is Y u = y0 and the result
// lies in the coordinates x = X u.
#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include "detail/h_representation.hpp"
#include "detail/polygon_clip.hpp"
#include "detail/subsets.hpp"
#include "gtmr/interrupt.hpp"
#include "gtmr/platform.hpp"
#include "gtmr/zero_moment.hpp"

namespace gtmr {

namespace {

constexpr int kMax = kMaxAnalysisRotors;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Gen6 = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMax>;
// Thinner slices go to the enumeration (docs/model.md 3.2, "When it applies").
constexpr double kThinSlice = 1e-4;

// A corner of a facet polygon: its point x and the facet it is on, in the facet's order.
struct Corner {
  Vec3 f;
  int facet;
};

// A facet of W U restricted to the slice: a . x <= b, with the generators in its hyperplane
// (bit mask) and the x and y parts of those at their upper bound.
struct Plane {
  Vec3 a;
  double b;
  unsigned in_plane, upper;  // bit j: generator j in the hyperplane; at its upper bound on the facet
  Vec3 f_base, m_base;
};

// A vertex of a clipped facet polygon with the plane of the edge that leaves it (-1: the
// starting square's).
struct Labelled {
  Vec3 f;
  int edge;
};

// Per-thread buffers: the sweep engine calls this once per design point.
struct Workspace {
  std::vector<Mat3> m_inverse;  // (M_T diag(u_max_T))^-1 per 3-subset T, by rank3()
  std::vector<char> regular;    // whether that 3-subset is regular
  std::vector<Plane> planes;    // every facet of W U with a force part, restricted to m = 0
  std::vector<Vec3> points;     // the corners found on one facet
  std::vector<Labelled> clip_a, clip_b;
  std::vector<double> side;  // the clipped polygon's corners' distances to the cutting plane
  std::vector<std::pair<double, double>> plane;
  std::vector<int> chain;
  std::vector<Corner> corners;  // every facet's polygon
  std::vector<int> order, vertex_of;
  std::vector<Vec3> vertices;
  std::vector<Vec3> polygon;   // one facet's
  std::vector<unsigned> wide;  // generator sets of the facets of more than five generators seen
};

// Rank of the 3-subset a < b < c of {0..n-1} in the combinatorial number system.
inline int rank3(int a, int b, int c) { return c * (c - 1) * (c - 2) / 6 + b * (b - 1) / 2 + a; }

// The unit normal of the hyperplane spanned by the 5 generators `cols` of G, or false when
// they do not span one: Gaussian elimination with full pivoting on the 5 x 6 matrix of their
// rows (a pivot below 1e-9 of the first is rank-deficient), then back-substitution for the
// kernel vector. A few hundred flops where a Householder QR of the 6 x 5 costs ten times that.
bool hyperplane_normal(const Gen6& G, const std::vector<int>& cols, Vec6& normal) {
  double B[5][6];
  for (int r = 0; r < 5; ++r)
    for (int c = 0; c < 6; ++c) B[r][c] = G(c, cols[static_cast<std::size_t>(r)]);
  int pivot_col[5];
  bool used[6] = {};
  double first = 0.0;
  for (int k = 0; k < 5; ++k) {
    int pr = k, pc = -1;
    double best = -1.0;
    for (int r = k; r < 5; ++r)
      for (int c = 0; c < 6; ++c)
        if (!used[c] && std::abs(B[r][c]) > best) {
          best = std::abs(B[r][c]);
          pr = r;
          pc = c;
        }
    if (k == 0) first = best;
    if (!(best > 1e-9 * first) || pc < 0) return false;
    if (pr != k)
      for (int c = 0; c < 6; ++c) std::swap(B[k][c], B[pr][c]);
    used[pc] = true;
    pivot_col[k] = pc;
    for (int r = k + 1; r < 5; ++r) {
      const double l = B[r][pc] / B[k][pc];
      if (l == 0.0) continue;
      for (int c = 0; c < 6; ++c) B[r][c] -= l * B[k][c];
    }
  }
  int free_col = 0;
  while (used[free_col]) ++free_col;
  normal.setZero();
  normal[free_col] = 1.0;
  for (int k = 4; k >= 0; --k) {
    double s = 0.0;
    for (int c = 0; c < 6; ++c)
      if (c != pivot_col[k]) s += B[k][c] * normal[c];
    normal[pivot_col[k]] = -s / B[k][pivot_col[k]];
  }
  normal.normalize();
  return true;
}

// The corners of `points` (in the plane through them with unit normal a) counter-clockwise
// about a, points within `tol` of an edge dropped: Andrew's monotone chain with a
// toleranced turn test (an exact hull would keep corners that only rounding moved out).
void polygon_hull(const std::vector<Vec3>& points, const Vec3& a, double tol, Workspace& ws, std::vector<Vec3>& out) {
  const Vec3 e1 = a.unitOrthogonal(), e2 = a.cross(e1);
  const std::size_t m = points.size();
  ws.plane.resize(m);
  ws.order.resize(m);
  for (std::size_t k = 0; k < m; ++k) {
    ws.plane[k] = {points[k].dot(e1), points[k].dot(e2)};
    ws.order[k] = static_cast<int>(k);
  }
  std::sort(ws.order.begin(), ws.order.end(), [&](int x, int y) {
    return ws.plane[static_cast<std::size_t>(x)] < ws.plane[static_cast<std::size_t>(y)];
  });
  // Left of the edge o -> p by more than tol times its length: a corner.
  auto left = [&](int o, int p, int q) {
    const auto &O = ws.plane[static_cast<std::size_t>(o)], &P = ws.plane[static_cast<std::size_t>(p)],
               &Q = ws.plane[static_cast<std::size_t>(q)];
    const double dx = Q.first - O.first, dy = Q.second - O.second;
    const double cross = (P.first - O.first) * dy - (P.second - O.second) * dx;
    return cross > 0.0 && cross * cross > tol * tol * (dx * dx + dy * dy);
  };
  ws.chain.clear();
  for (int pass = 0; pass < 2; ++pass) {
    const std::size_t start = ws.chain.size();
    for (std::size_t s = 0; s < m; ++s) {
      const int k = ws.order[pass == 0 ? s : m - 1 - s];
      while (ws.chain.size() >= start + 2 && !left(ws.chain[ws.chain.size() - 2], ws.chain[ws.chain.size() - 1], k))
        ws.chain.pop_back();
      ws.chain.push_back(k);
    }
    ws.chain.pop_back();  // the last point starts the other chain
  }
  out.clear();
  for (int k : ws.chain) {
    const Vec3& f = points[static_cast<std::size_t>(k)];
    if (out.empty() || (out.back() - f).cwiseAbs().maxCoeff() > tol) out.push_back(f);
  }
  while (out.size() > 1 && (out.back() - out.front()).cwiseAbs().maxCoeff() <= tol) out.pop_back();
}

}  // namespace

bool detail::wrench_slice(const Mat3X& X, const Mat3X& Y, const VecX& u_max, const Vec3& y0, Polytope& out) {
  int idx[kMax];
  int n = 0;
  for (Eigen::Index i = 0; i < u_max.size(); ++i)
    if (u_max[i] > 0.0) {
      if (n == kMax) return false;
      idx[n++] = static_cast<int>(i);
    }
  if (n < 6) return false;  // rank W = 6 needs six generators
  // Generators g_j = (X, Y) e_j u_max_j of the working rotors; inputs become
  // t_j = u_j / u_max_j in [0, 1].
  Gen6 G(6, n);
  double g_norm[kMax];
  double scale = 0.0, reach = 0.0;  // the largest generator; a bound on |x| over the slice
  for (int j = 0; j < n; ++j) {
    const double u = u_max[idx[j]];
    G.col(j) << X.col(idx[j]) * u, Y.col(idx[j]) * u;
    g_norm[j] = G.col(j).norm();
    if (!(g_norm[j] > 0.0)) return false;
    scale = std::max(scale, g_norm[j]);
    reach += G.block<3, 1>(0, j).norm();
  }
  thread_local Workspace ws;
  const double t_tol = 1e-12, tol = 1e-10 * scale;

  // The facets of W U: a hyperplane per 5-subset of generators spanning one, each once.
  ws.planes.clear();
  ws.wide.clear();
  bool degenerate = false;
  for_each_subset(n, 5, [&](const std::vector<int>& C) {
    if (degenerate) return;
    poll_interrupt(static_cast<std::size_t>(n));
    // Five generators of a hyperplane of more than five already taken: the same hyperplane.
    unsigned subset = 0;
    for (int j : C) subset |= 1u << j;
    for (unsigned w : ws.wide)
      if ((subset & ~w) == 0u) return;
    Vec6 nu;
    if (!hyperplane_normal(G, C, nu)) return;
    // The generators in the hyperplane: C and any other within rounding of it.
    unsigned in_plane = 0;
    int k_H = 0;
    double dots[kMax];
    for (int j = 0; j < n; ++j) {
      dots[j] = nu.dot(G.col(j));
      if (std::abs(dots[j]) <= 1e-9 * g_norm[j]) {
        dots[j] = 0.0;
        in_plane |= 1u << j;
        ++k_H;
      }
    }
    if (k_H > 5) {
      // A facet of more than five generators, once; all of them in one hyperplane is rank W < 6.
      if (k_H == n) {
        degenerate = true;
        return;
      }
      ws.wide.push_back(in_plane);
    }
    const double nf = nu.head<3>().norm();
    for (int side : {1, -1}) {
      Plane q{Vec3::Zero(), 0.0, in_plane, 0u, Vec3::Zero(), Vec3::Zero()};
      // On the facet of outer normal side * nu, t_j = 1 where side * nu . g_j > 0.
      for (int j = 0; j < n; ++j)
        if (side * dots[j] > 0.0) {
          q.upper |= 1u << j;
          q.f_base += G.block<3, 1>(0, j);
          q.m_base += G.block<3, 1>(3, j);
          q.b += side * dots[j];
        }
      q.b -= side * nu.tail<3>().dot(y0);  // the plane on the slice y = y0
      if (!(nf > 1e-9)) {
        // Nearly no x part: 0 <= h on the slice, unless the plane could reach it.
        if (q.b > nf * reach) continue;
        degenerate = true;
        return;
      }
      q.a = side * nu.head<3>() / nf;
      q.b /= nf;
      ws.planes.push_back(q);
    }
  });
  if (degenerate) return false;

  // Each plane's polygon on the slice. A facet of five generators: its corners have 2 of them
  // at a bound and 3 (T) solved from M u = 0 (one 3x3 inverse per T). A wider one: the plane
  // clipped by every other (fewer planes then, and far fewer than its corners' candidates).
  const int triples = n * (n - 1) * (n - 2) / 6;
  ws.m_inverse.resize(static_cast<std::size_t>(triples));
  ws.regular.assign(static_cast<std::size_t>(triples), 2);  // 2: not computed yet
  auto inverse = [&](int a, int b, int c) -> const Mat3* {
    const auto r = static_cast<std::size_t>(rank3(a, b, c));
    if (ws.regular[r] == 2) {
      Mat3 MT;
      MT << G.block<3, 1>(3, a), G.block<3, 1>(3, b), G.block<3, 1>(3, c);
      // A singular M_T carries no vertex of a solid Z0; the surface checks below catch the rest.
      const double det = MT.determinant();
      ws.regular[r] =
          std::abs(det) > 1e-9 * G.block<3, 1>(3, a).norm() * G.block<3, 1>(3, b).norm() * G.block<3, 1>(3, c).norm();
      if (ws.regular[r]) ws.m_inverse[r] = MT.inverse();
    }
    return ws.regular[r] ? &ws.m_inverse[r] : nullptr;
  };
  HalfSpaces hrep;
  hrep.reserve(ws.planes.size());
  std::vector<Vec3>& polygon = ws.polygon;
  ws.corners.clear();
  int facet_count = 0;
  for (std::size_t p = 0; p < ws.planes.size(); ++p) {
    const Plane& q = ws.planes[p];
    int H[kMax], k_H = 0;
    for (int j = 0; j < n; ++j)
      if (q.in_plane & (1u << j)) H[k_H++] = j;
    if (k_H == 5) {
      ws.points.clear();
      for (int x = 0; x < 5; ++x)
        for (int y = x + 1; y < 5; ++y) {
          int T[3], t = 0;
          for (int k = 0; k < 5; ++k)
            if (k != x && k != y) T[t++] = H[k];
          const Mat3* Minv = inverse(T[0], T[1], T[2]);
          if (Minv == nullptr) continue;
          for (int bits = 0; bits < 4; ++bits) {
            Vec3 m = q.m_base, f = q.f_base;
            if (bits & 1) {
              m += G.block<3, 1>(3, H[x]);
              f += G.block<3, 1>(0, H[x]);
            }
            if (bits & 2) {
              m += G.block<3, 1>(3, H[y]);
              f += G.block<3, 1>(0, H[y]);
            }
            const Vec3 tT = *Minv * (y0 - m);
            if (!(tT.minCoeff() >= -t_tol && tT.maxCoeff() <= 1.0 + t_tol)) continue;
            for (int k = 0; k < 3; ++k) f += std::clamp(tT[k], 0.0, 1.0) * G.block<3, 1>(0, T[k]);
            ws.points.push_back(f);
          }
        }
      if (ws.points.size() < 3) continue;  // the plane misses the slice or touches it in an edge
      polygon_hull(ws.points, q.a, tol, ws, polygon);
    } else {
      const Vec3 o = q.a * q.b, e1 = q.a.unitOrthogonal(), e2 = q.a.cross(e1);
      const double R = 2.0 * reach + std::abs(q.b);
      ws.clip_a = {{o + R * (e1 + e2), -1}, {o + R * (e2 - e1), -1}, {o - R * (e1 + e2), -1}, {o + R * (e1 - e2), -1}};
      // A new corner's edge: along the cutting plane r when it enters, else the edge it is on.
      const auto point = [](const Labelled& c) -> const Vec3& { return c.f; };
      for (std::size_t r = 0; r < ws.planes.size() && ws.clip_a.size() >= 3; ++r) {
        const auto cut = [r](const Labelled& c, const Labelled& d, double t, bool entering) {
          return Labelled{c.f + (d.f - c.f) * t, entering ? static_cast<int>(r) : c.edge};
        };
        if (r != p &&
            detail::clip_convex_polygon(ws.clip_a, ws.planes[r].a, ws.planes[r].b, ws.side, ws.clip_b, point, cut))
          std::swap(ws.clip_a, ws.clip_b);
      }
      // Each corner is on this plane and those of its two edges: the generators in all three
      // hyperplanes are free, every other sits at the bound its facets give, so the corner is
      // a basic solution; solved as one (the clipped point carries the planes' rounding).
      polygon.clear();
      const std::size_t m = ws.clip_a.size();
      for (std::size_t k = 0; k < m; ++k) {
        const int in = ws.clip_a[(k + m - 1) % m].edge, leave = ws.clip_a[k].edge;
        if (in < 0 || leave < 0) return false;  // unbounded: not a facet of a bounded slice
        const Plane &u = ws.planes[static_cast<std::size_t>(in)], &v = ws.planes[static_cast<std::size_t>(leave)];
        const unsigned free = q.in_plane & u.in_plane & v.in_plane;
        int T[3], t = 0;
        for (int j = 0; j < n && t <= 3; ++j)
          if (free & (1u << j)) {
            if (t < 3) T[t] = j;
            ++t;
          }
        Vec3 f = ws.clip_a[k].f;
        const Mat3* Minv = t == 3 ? inverse(T[0], T[1], T[2]) : nullptr;
        if (Minv != nullptr) {  // else a corner where the slice meets a lower face: kept as clipped
          Vec3 mo = Vec3::Zero(), fb = Vec3::Zero();
          for (int j = 0; j < n; ++j) {
            if (free & (1u << j)) continue;
            const Plane& from = !(q.in_plane & (1u << j)) ? q : !(u.in_plane & (1u << j)) ? u : v;
            if (from.upper & (1u << j)) {
              mo += G.block<3, 1>(3, j);
              fb += G.block<3, 1>(0, j);
            }
          }
          const Vec3 tT = *Minv * (y0 - mo);
          for (int k3 = 0; k3 < 3; ++k3) fb += std::clamp(tT[k3], 0.0, 1.0) * G.block<3, 1>(0, T[k3]);
          // The basic solution of that corner, if it is one (within rounding of the clipped point).
          if (tT.minCoeff() >= -1e-9 && tT.maxCoeff() <= 1.0 + 1e-9 && (fb - f).cwiseAbs().maxCoeff() <= 1e-8 * scale)
            f = fb;
        }
        // Clipping through a corner leaves copies of it.
        if (polygon.empty() || (polygon.back() - f).cwiseAbs().maxCoeff() > tol) polygon.push_back(f);
      }
      while (polygon.size() > 1 && (polygon.back() - polygon.front()).cwiseAbs().maxCoeff() <= tol) polygon.pop_back();
    }
    const double area = polygon.size() >= 3 ? polygon_area(polygon, q.a) : 0.0;
    if (!(area > 1e-12 * scale * scale)) continue;  // touches the slice in an edge or a point
    hrep.add(q.a, q.b);
    for (const Vec3& f : polygon) ws.corners.push_back({f, facet_count});
    ++facet_count;
  }
  if (facet_count < 4) return false;

  // One vertex per point: corners closer than tol (per coordinate) merge.
  const std::size_t nc = ws.corners.size();
  ws.order.resize(nc);
  for (std::size_t k = 0; k < nc; ++k) ws.order[k] = static_cast<int>(k);
  std::sort(ws.order.begin(), ws.order.end(), [&](int x, int y) {
    return ws.corners[static_cast<std::size_t>(x)].f.x() < ws.corners[static_cast<std::size_t>(y)].f.x();
  });
  ws.vertex_of.assign(nc, -1);
  ws.vertices.clear();
  for (std::size_t s = 0; s < nc; ++s) {
    const int k = ws.order[s];
    const Vec3& f = ws.corners[static_cast<std::size_t>(k)].f;
    int found = -1;
    for (std::size_t back = s; back-- > 0;) {
      const int other = ws.order[back];
      const Vec3& g = ws.corners[static_cast<std::size_t>(other)].f;
      if (f.x() - g.x() > tol) break;
      if ((f - g).cwiseAbs().maxCoeff() <= tol) {
        found = ws.vertex_of[static_cast<std::size_t>(other)];
        break;
      }
    }
    if (found < 0) {
      found = static_cast<int>(ws.vertices.size());
      ws.vertices.push_back(f);
    }
    ws.vertex_of[static_cast<std::size_t>(k)] = found;
  }
  std::vector<std::vector<int>> facets(static_cast<std::size_t>(facet_count));
  for (std::size_t k = 0, start = 0; k <= nc; ++k)  // each facet's corners are contiguous: reserve once
    if (k == nc || ws.corners[k].facet != ws.corners[start].facet) {
      if (k > start) facets[static_cast<std::size_t>(ws.corners[start].facet)].reserve(k - start);
      start = k;
    }
  for (std::size_t k = 0; k < nc; ++k) {
    auto& facet = facets[static_cast<std::size_t>(ws.corners[k].facet)];
    const int v = ws.vertex_of[k];
    if (facet.empty() || (facet.back() != v && facet.front() != v)) facet.push_back(v);
  }

  // Volume as cones from the origin. A closed convex surface has sum_k area_k a_k = 0, every
  // edge on two facets, V - E + F = 2 and no facet twice; anything else is a degenerate slice
  // for the enumeration to decide.
  MatX3 normals;
  VecX offsets;
  hrep.write(normals, offsets);
  // The areas from the merged vertices, not from each facet's own clipped corners: a copy
  // of a vertex clipped on one facet can be rounded farther than the one kept.
  double volume = 0.0, surface = 0.0;
  Vec3 closure = Vec3::Zero();
  std::size_t incidences = 0;
  for (std::size_t q = 0; q < facets.size(); ++q) {
    if (facets[q].size() < 3) return false;
    const Vec3 a = normals.row(static_cast<Eigen::Index>(q)).transpose();
    ws.polygon.clear();
    for (int v : facets[q]) ws.polygon.push_back(ws.vertices[static_cast<std::size_t>(v)]);
    const double area = polygon_area(ws.polygon, a);
    volume += offsets[static_cast<Eigen::Index>(q)] * area / 3.0;
    closure += area * a;
    surface += area;
    incidences += facets[q].size();
  }
  if (!(closure.norm() <= 1e-9 * surface)) return false;
  // A slice thinner than kThinSlice of its extent (2 V / S is the thickness of a slab): the
  // clipped corners' rounding grows as one over the thickness, the enumeration's does not.
  Vec3 low = ws.vertices.front(), high = low;
  for (const Vec3& f : ws.vertices) {
    low = low.cwiseMin(f);
    high = high.cwiseMax(f);
  }
  if (!(2.0 * volume >= kThinSlice * surface * (high - low).maxCoeff())) return false;
  auto edges = detail::facet_edges(facets);
  const auto V = static_cast<long>(ws.vertices.size()), E = static_cast<long>(edges.size()),
             Fc = static_cast<long>(facets.size());
  if (2 * static_cast<std::size_t>(E) != incidences || V - E + Fc != 2) return false;
  for (Eigen::Index q = 0; q < normals.rows(); ++q)
    for (Eigen::Index r = q + 1; r < normals.rows(); ++r)
      if (normals.row(q).dot(normals.row(r)) > 1.0 - 1e-12) return false;

  out = Polytope{};
  out.dimension = 3;
  out.volume = volume;
  out.vertices.resize(3, V);
  for (long k = 0; k < V; ++k) out.vertices.col(k) = ws.vertices[static_cast<std::size_t>(k)];
  out.A = std::move(normals);
  out.b = std::move(offsets);
  out.facets = std::move(facets);
  out.edges = std::move(edges);
  return true;
}

}  // namespace gtmr
