// Convex hulls of 3-D point sets (polytope.hpp): CGAL's triangulation on the points in
// units of their largest coordinate, toleranced facets with an exact-face fallback, flat
// point sets as polygons, segments or points (docs/model.md section 3.2, "Polytope
// representation").
#include "gtmr/polytope.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <stdexcept>
#include <string>

// GCC 12 at -O3 reports the locate outputs of Triangulation_3::insert as maybe
// uninitialized (locate always sets them): a false positive inside CGAL, silenced there only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <CGAL/Convex_hull_traits_adapter_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <CGAL/convex_hull_2.h>
#include <CGAL/property_map.h>
#pragma GCC diagnostic pop

#include "detail/h_representation.hpp"
#include "gtmr/interrupt.hpp"

namespace gtmr {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
struct VertexId {
  int id = -1;
};
using Vb = CGAL::Triangulation_vertex_base_with_info_3<VertexId, K>;
using Tds = CGAL::Triangulation_data_structure_3<Vb>;
using Triangulation = CGAL::Triangulation_3<K, Tds>;

// Hull triangles with area below this fraction of their longest edge squared are slivers.
constexpr double kSliverQuality = 1e-8;

// (b - a) x (c - a) in double-double arithmetic (error-free sums and FMA
// products), rounded once: accurate to the last bit even for the thinnest
// triangles, so that facet planes are those of the exact input points.
Vec3 accurate_cross(const Vec3& a, const Vec3& b, const Vec3& c) {
  struct DD {
    double hi, lo;
  };
  auto two_sum = [](double x, double y) {
    const double s = x + y, bb = s - x;
    return DD{s, (x - (s - bb)) + (y - bb)};
  };
  auto mul = [](const DD& x, const DD& y) {
    const double p = x.hi * y.hi;
    return DD{p, std::fma(x.hi, y.hi, -p) + x.hi * y.lo + x.lo * y.hi};
  };
  auto minus = [&](const DD& x, const DD& y) {  // x - y rounded to double
    const DD s = two_sum(x.hi, -y.hi);
    return s.hi + (s.lo + (x.lo - y.lo));
  };
  DD d1[3], d2[3];
  for (int i = 0; i < 3; ++i) {
    d1[i] = two_sum(b[i], -a[i]);
    d2[i] = two_sum(c[i], -a[i]);
  }
  return Vec3(minus(mul(d1[1], d2[2]), mul(d1[2], d2[1])), minus(mul(d1[2], d2[0]), mul(d1[0], d2[2])),
              minus(mul(d1[0], d2[1]), mul(d1[1], d2[0])));
}

// Points closer than tol (per coordinate) merge, first one kept.
std::vector<Vec3> unique_points(const Mat3X& pts, double tol) {
  std::vector<int> order(static_cast<std::size_t>(pts.cols()));
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int i, int j) { return pts(0, i) < pts(0, j); });
  std::vector<Vec3> out;
  std::vector<double> xs;
  out.reserve(order.size());
  xs.reserve(order.size());
  for (int i : order) {
    const Vec3 p = pts.col(i);
    bool dup = false;
    for (std::size_t k = out.size(); k-- > 0;) {
      if (p.x() - xs[k] > tol) break;
      if ((out[k] - p).cwiseAbs().maxCoeff() <= tol) {
        dup = true;
        break;
      }
    }
    if (!dup) {
      out.push_back(p);
      xs.push_back(p.x());
    }
  }
  return out;
}

struct Frame {
  int dim = 0;
  Vec3 origin = Vec3::Zero(), u = Vec3::UnitX(), v = Vec3::UnitY(), n = Vec3::UnitZ();
  double diameter = 0.0;
};

// Affine dimension within kGeometryTolerance, with an orthonormal frame (u, v, n).
Frame affine_frame(const std::vector<Vec3>& P) {
  Frame f;
  f.origin = P[0];
  double d1 = 0.0, magnitude = 0.0;
  std::size_t i1 = 0;
  for (std::size_t i = 0; i < P.size(); ++i) {
    magnitude = std::max(magnitude, P[i].cwiseAbs().maxCoeff());
    const double d = (P[i] - P[0]).norm();
    if (d > d1) {
      d1 = d;
      i1 = i;
    }
  }
  f.diameter = d1;
  if (!(d1 > kGeometryTolerance * magnitude) || d1 == 0.0) {
    f.dim = 0;
    return f;
  }
  f.u = (P[i1] - P[0]) / d1;
  double d2 = 0.0;
  std::size_t i2 = 0;
  for (std::size_t i = 0; i < P.size(); ++i) {
    const Vec3 w = P[i] - P[0];
    const double d = (w - w.dot(f.u) * f.u).norm();
    if (d > d2) {
      d2 = d;
      i2 = i;
    }
  }
  f.n = f.u.unitOrthogonal();
  f.v = f.n.cross(f.u);
  if (!(d2 > kGeometryTolerance * d1)) {
    f.dim = 1;
    return f;
  }
  f.n = accurate_cross(P[0], P[i1], P[i2]).normalized();
  f.v = f.n.cross(f.u);
  double d3 = 0.0;
  for (const Vec3& p : P) d3 = std::max(d3, std::abs(f.n.dot(p - P[0])));
  f.dim = d3 > kGeometryTolerance * d1 ? 3 : 2;
  return f;
}

void set_vertices(Polytope& poly, const std::vector<Vec3>& V) {
  poly.vertices.resize(3, static_cast<Eigen::Index>(V.size()));
  for (std::size_t i = 0; i < V.size(); ++i) poly.vertices.col(static_cast<Eigen::Index>(i)) = V[i];
}

bool collinear(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e1 = b - a, e2 = c - b;
  return e1.cross(e2).norm() <= kGeometryTolerance * e1.norm() * e2.norm() || e1.norm() == 0.0 || e2.norm() == 0.0;
}

// Drops loop vertices where the boundary goes straight on.
std::vector<int> drop_collinear(std::vector<int> loop, const std::vector<Vec3>& P) {
  bool changed = true;
  while (changed && loop.size() > 3) {
    changed = false;
    for (std::size_t k = 0; k < loop.size() && loop.size() > 3; ++k) {
      const std::size_t m = loop.size();
      if (collinear(P[static_cast<std::size_t>(loop[(k + m - 1) % m])], P[static_cast<std::size_t>(loop[k])],
                    P[static_cast<std::size_t>(loop[(k + 1) % m])])) {
        loop.erase(loop.begin() + static_cast<std::ptrdiff_t>(k));
        changed = true;
      }
    }
  }
  return loop;
}

Polytope flat_polytope(const std::vector<Vec3>& P, const Frame& f) {
  Polytope poly;
  poly.dimension = f.dim;
  detail::HalfSpaces hrep;
  if (f.dim == 0) {
    set_vertices(poly, {P[0]});
    for (int j = 0; j < 3; ++j) hrep.add_slab(Vec3::Unit(j), P[0][j], P[0][j]);
  } else if (f.dim == 1) {
    std::size_t lo = 0, hi = 0;
    for (std::size_t i = 0; i < P.size(); ++i) {
      const double s = f.u.dot(P[i]);
      if (s < f.u.dot(P[lo])) lo = i;
      if (s > f.u.dot(P[hi])) hi = i;
    }
    set_vertices(poly, {P[lo], P[hi]});
    hrep.add_slab(f.u, f.u.dot(P[lo]), f.u.dot(P[hi]));
    for (const Vec3& w : {f.v, f.n}) {  // the thin box around the (straight within tolerance) points
      double lo_w = std::numeric_limits<double>::infinity(), hi_w = -lo_w;
      for (const Vec3& p : P) {
        lo_w = std::min(lo_w, w.dot(p));
        hi_w = std::max(hi_w, w.dot(p));
      }
      hrep.add_slab(w, lo_w, hi_w);
    }
    poly.facets.push_back({0, 1});
  } else {
    std::vector<K::Point_2> pts2;
    for (const Vec3& p : P) pts2.emplace_back(f.u.dot(p - f.origin), f.v.dot(p - f.origin));
    std::vector<std::size_t> idx(P.size()), hull;
    std::iota(idx.begin(), idx.end(), 0);
    using Traits = CGAL::Convex_hull_traits_adapter_2<K, CGAL::Pointer_property_map<K::Point_2>::type>;
    CGAL::convex_hull_2(idx.begin(), idx.end(), std::back_inserter(hull), Traits(CGAL::make_property_map(pts2)));
    std::vector<int> loop(hull.begin(), hull.end());
    loop = drop_collinear(loop, P);
    std::vector<Vec3> V;
    std::vector<int> polygon;
    for (int i : loop) {
      polygon.push_back(static_cast<int>(V.size()));
      V.push_back(P[static_cast<std::size_t>(i)]);
    }
    set_vertices(poly, V);
    double lo_n = std::numeric_limits<double>::infinity(), hi_n = -lo_n;
    for (const Vec3& p : P) {
      lo_n = std::min(lo_n, f.n.dot(p));
      hi_n = std::max(hi_n, f.n.dot(p));
    }
    hrep.add_slab(f.n, lo_n, hi_n);  // the slab of the (flat within tolerance) points
    // In-plane edge normals from the same plane coordinates the 2-D hull's exact
    // predicates saw, so that the H-representation agrees with the polygon.
    for (std::size_t k = 0; k < loop.size(); ++k) {
      const K::Point_2& a = pts2[static_cast<std::size_t>(loop[k])];
      const K::Point_2& b = pts2[static_cast<std::size_t>(loop[(k + 1) % loop.size()])];
      const Vec3 e = ((b.y() - a.y()) * f.u - (b.x() - a.x()) * f.v).normalized();
      hrep.add(e, std::max(e.dot(V[k]), e.dot(V[(k + 1) % V.size()])));
    }
    poly.facets.push_back(polygon);
  }
  hrep.write(poly.A, poly.b);
  poly.edges = detail::facet_edges(poly.facets);
  return poly;
}

int find_root(std::vector<int>& parent, int x) {
  while (parent[static_cast<std::size_t>(x)] != x) {
    parent[static_cast<std::size_t>(x)] = parent[static_cast<std::size_t>(parent[static_cast<std::size_t>(x)])];
    x = parent[static_cast<std::size_t>(x)];
  }
  return x;
}

// The triangulated hull surface of P: outward triangles (ids into P) and the
// enclosed volume. solid = false when CGAL finds P flat (then no triangles).
struct HullTriangle {
  std::array<int, 3> v;
  Vec3 n;
  double b;
  double area;
  bool sliver;
};
struct HullSurface {
  bool solid = false;
  std::vector<HullTriangle> tris;
  double volume = 0.0;
};

HullSurface hull_surface(const std::vector<Vec3>& P) {
  HullSurface out;
  Triangulation t;
  Triangulation::Cell_handle hint;
  for (std::size_t i = 0; i < P.size(); ++i) {
    poll_interrupt(256);  // an insertion: about a microsecond
    const auto vh = t.insert(K::Point_3(P[i].x(), P[i].y(), P[i].z()), hint);
    if (vh->info().id < 0) vh->info().id = static_cast<int>(i);
    hint = vh->cell();
  }
  if (t.dimension() < 3) return out;
  out.solid = true;
  std::vector<Triangulation::Cell_handle> cells;
  t.incident_cells(t.infinite_vertex(), std::back_inserter(cells));
  Vec3 inside = Vec3::Zero();
  int count = 0;
  for (auto v = t.finite_vertices_begin(); v != t.finite_vertices_end(); ++v, ++count)
    inside += P[static_cast<std::size_t>(v->info().id)];
  inside /= count;

  out.tris.reserve(cells.size());
  for (const auto& c : cells) {
    const int inf = c->index(t.infinite_vertex());
    std::array<int, 3> v;
    for (int j = 0; j < 3; ++j) v[static_cast<std::size_t>(j)] = c->vertex((inf + 1 + j) % 4)->info().id;
    const Vec3 &a = P[static_cast<std::size_t>(v[0])], &b = P[static_cast<std::size_t>(v[1])],
               &cc = P[static_cast<std::size_t>(v[2])];
    Vec3 n = accurate_cross(a, b, cc);
    if (n.dot(a - inside) < 0.0) {
      std::swap(v[1], v[2]);
      n = -n;
    }
    const double twice_area = n.norm();
    out.volume += n.dot(a - inside) / 6.0;
    const double longest = std::max({(b - a).squaredNorm(), (cc - b).squaredNorm(), (a - cc).squaredNorm()});
    // A sliver's normal is dominated by rounding: it must not decide a facet plane.
    const bool sliver = !(twice_area > kSliverQuality * longest);
    if (twice_area > 0.0) n /= twice_area;
    out.tris.push_back({v, n, n.dot(a), 0.5 * twice_area, sliver});
  }
  return out;
}

// The directed edges of the triangulated hull surface, sorted: each occurs once,
// and its reverse belongs to the neighbouring triangle.
struct HullEdge {
  int a, b, tri;
};
struct HullEdges {
  std::vector<HullEdge> edges;
  int neighbour(int a, int b) const {  // the triangle holding a -> b, or -1
    const auto it = std::lower_bound(edges.begin(), edges.end(), HullEdge{a, b, 0}, less);
    return (it != edges.end() && it->a == a && it->b == b) ? it->tri : -1;
  }
  static bool less(const HullEdge& x, const HullEdge& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; }
};

HullEdges hull_edges(const std::vector<HullTriangle>& tris) {
  HullEdges out;
  out.edges.reserve(3 * tris.size());
  for (std::size_t k = 0; k < tris.size(); ++k)
    for (int j = 0; j < 3; ++j)
      out.edges.push_back({tris[k].v[static_cast<std::size_t>(j)], tris[k].v[static_cast<std::size_t>((j + 1) % 3)],
                           static_cast<int>(k)});
  std::sort(out.edges.begin(), out.edges.end(), HullEdges::less);
  return out;
}

// Facet loops (indices into P) -> the polytope's vertices (the loops' corners,
// renumbered), facets, H-representation and edges.
void assemble(Polytope& poly, const std::vector<Vec3>& P, std::vector<std::vector<int>> loops,
              const detail::HalfSpaces& hrep) {
  std::vector<int> corner(P.size(), -1);
  std::vector<Vec3> V;
  for (auto& loop : loops)
    for (int& i : loop) {
      int& c = corner[static_cast<std::size_t>(i)];
      if (c < 0) {
        c = static_cast<int>(V.size());
        V.push_back(P[static_cast<std::size_t>(i)]);
      }
      i = c;
    }
  poly.facets = std::move(loops);
  set_vertices(poly, V);
  hrep.write(poly.A, poly.b);
  poly.edges = detail::facet_edges(poly.facets);
}

// The exact faces of the hull of the (rounded) points: adjacent hull triangles join
// when CGAL's exact orientation test finds them coplanar. Always a consistent closed
// surface; degenerate inputs may show more facets than the ideal polytope.
Polytope exact_faces(const std::vector<Vec3>& P, const std::vector<HullTriangle>& tris, const HullEdges& surface_edges,
                     double volume) {
  const std::vector<HullEdge>& edges = surface_edges.edges;
  auto neighbour = [&](int a, int b) { return surface_edges.neighbour(a, b); };
  auto point = [&](int i) {
    const Vec3& p = P[static_cast<std::size_t>(i)];
    return K::Point_3(p.x(), p.y(), p.z());
  };
  std::vector<int> parent(tris.size());
  std::iota(parent.begin(), parent.end(), 0);
  for (const HullEdge& e : edges) {
    const int o = neighbour(e.b, e.a);
    if (o < e.tri) continue;
    const auto& t = tris[static_cast<std::size_t>(e.tri)].v;
    int d = -1;
    for (int q : tris[static_cast<std::size_t>(o)].v)
      if (q != e.a && q != e.b) d = q;
    if (CGAL::orientation(point(t[0]), point(t[1]), point(t[2]), point(d)) == CGAL::COPLANAR)
      parent[static_cast<std::size_t>(find_root(parent, e.tri))] = find_root(parent, o);
  }
  std::vector<int> root(tris.size());
  for (std::size_t k = 0; k < tris.size(); ++k) root[k] = find_root(parent, static_cast<int>(k));
  std::vector<std::vector<int>> loops;
  detail::HalfSpaces hrep;
  // Each face's boundary: its directed edges whose reverse lies in another face.
  std::vector<std::vector<int>> boundary(tris.size());  // edge indices, by face root
  for (std::size_t i = 0; i < edges.size(); ++i) {
    const HullEdge& e = edges[i];
    const int o = neighbour(e.b, e.a);
    if (o < 0 || root[static_cast<std::size_t>(o)] != root[static_cast<std::size_t>(e.tri)])
      boundary[static_cast<std::size_t>(root[static_cast<std::size_t>(e.tri)])].push_back(static_cast<int>(i));
  }
  std::vector<int> best(tris.size(), -1);  // the face's largest triangle: its plane
  for (std::size_t k = 0; k < tris.size(); ++k) {
    int& b = best[static_cast<std::size_t>(root[k])];
    if (b < 0 || tris[k].area > tris[static_cast<std::size_t>(b)].area) b = static_cast<int>(k);
  }
  std::vector<int> next(P.size(), -1);
  for (std::size_t g = 0; g < tris.size(); ++g) {
    if (boundary[g].empty()) continue;
    for (int i : boundary[g])
      next[static_cast<std::size_t>(edges[static_cast<std::size_t>(i)].a)] = edges[static_cast<std::size_t>(i)].b;
    const int start = edges[static_cast<std::size_t>(boundary[g].front())].a;
    std::vector<int> loop{start};
    for (int v = next[static_cast<std::size_t>(start)]; v != start && v >= 0 && loop.size() <= P.size();
         v = next[static_cast<std::size_t>(v)])
      loop.push_back(v);
    const HullTriangle& t = tris[static_cast<std::size_t>(best[g])];
    hrep.add(t.n, t.b);
    loops.push_back(std::move(loop));
  }
  Polytope poly;
  poly.dimension = 3;
  poly.volume = volume;
  assemble(poly, P, std::move(loops), hrep);
  return poly;
}

Polytope solid_polytope(const std::vector<Vec3>& P, const Frame& frame) {
  HullSurface surface = hull_surface(P);
  if (!surface.solid) {
    Frame flat = frame;
    flat.dim = 2;
    return flat_polytope(P, flat);
  }
  std::vector<HullTriangle>& tris = surface.tris;
  const double volume = surface.volume;

  // Merge adjacent hull triangles that are coplanar within the tolerance.
  const double plane_tol = kGeometryTolerance * frame.diameter;
  const HullEdges surface_edges = hull_edges(tris);
  const std::vector<HullEdge>& edges = surface_edges.edges;
  auto neighbour = [&](int a, int b) { return surface_edges.neighbour(a, b); };
  auto within = [&](const Vec3& n, double b, const std::array<int, 3>& v) {
    for (int q : v)
      if (!(std::abs(n.dot(P[static_cast<std::size_t>(q)]) - b) <= plane_tol)) return false;
    return true;
  };
  std::vector<int> parent(tris.size());
  std::iota(parent.begin(), parent.end(), 0);
  // 1. Well-shaped triangles whose planes agree both ways.
  for (const HullEdge& e : edges) {
    const int o = neighbour(e.b, e.a);
    if (o < e.tri) continue;  // each pair once
    const HullTriangle& t1 = tris[static_cast<std::size_t>(e.tri)];
    const HullTriangle& t2 = tris[static_cast<std::size_t>(o)];
    if (t1.sliver || t2.sliver) continue;
    if (t1.n.dot(t2.n) > 0.0 && within(t1.n, t1.b, t2.v) && within(t2.n, t2.b, t1.v))
      parent[static_cast<std::size_t>(find_root(parent, e.tri))] = find_root(parent, o);
  }
  // 2. Slivers join an adjacent facet whose plane holds all their vertices;
  //    repeated so that chains of slivers resolve from their well-shaped ends.
  std::vector<char> placed(tris.size());
  for (std::size_t k = 0; k < tris.size(); ++k) placed[k] = !tris[k].sliver;
  for (bool progress = true; progress;) {
    progress = false;
    for (std::size_t k = 0; k < tris.size(); ++k) {
      if (placed[k]) continue;
      for (int j = 0; j < 3 && !placed[k]; ++j) {
        const int o =
            neighbour(tris[k].v[static_cast<std::size_t>((j + 1) % 3)], tris[k].v[static_cast<std::size_t>(j)]);
        if (o < 0 || !placed[static_cast<std::size_t>(o)]) continue;
        const HullTriangle& ref = tris[static_cast<std::size_t>(find_root(parent, o))];
        const HullTriangle& nb = tris[static_cast<std::size_t>(o)];
        const HullTriangle& plane = ref.sliver ? nb : ref;
        if (within(plane.n, plane.b, tris[k].v)) {
          parent[k] = find_root(parent, o);
          placed[k] = 1;
          progress = true;
        }
      }
    }
  }

  Polytope poly;
  poly.dimension = 3;
  poly.volume = volume;
  detail::HalfSpaces hrep;
  std::vector<std::vector<int>> loops;
  std::vector<int> root(tris.size());
  for (std::size_t k = 0; k < tris.size(); ++k) root[k] = find_root(parent, static_cast<int>(k));
  // Each group's plane: area-weighted normal of the well-shaped members; a group of
  // slivers only (a thin strip of the hull) takes its largest sliver's plane.
  struct Group {
    Vec3 n;
    double b;
    double area;
    std::vector<int> members;
  };
  std::vector<Group> groups;
  for (std::size_t g = 0; g < tris.size(); ++g) {
    if (root[g] != static_cast<int>(g)) continue;
    Vec3 n = Vec3::Zero(), strip = Vec3::Zero();
    double strip_area = -1.0, area = 0.0;
    std::vector<int> members;
    for (std::size_t k = 0; k < tris.size(); ++k) {
      if (root[k] != static_cast<int>(g)) continue;
      area += tris[k].area;
      if (!tris[k].sliver)
        n += tris[k].area * tris[k].n;
      else if (tris[k].area > strip_area) {
        strip_area = tris[k].area;
        strip = tris[k].n;
      }
      for (int q : tris[k].v) members.push_back(q);
    }
    if (!(n.norm() > 0.0)) n = strip;
    if (!(n.norm() > 0.0)) continue;
    n.normalize();
    std::sort(members.begin(), members.end());
    members.erase(std::unique(members.begin(), members.end()), members.end());
    double b = -std::numeric_limits<double>::infinity();
    for (int q : members) b = std::max(b, n.dot(P[static_cast<std::size_t>(q)]));
    groups.push_back({n, b, area, std::move(members)});
  }
  // Groups on one supporting plane are one facet (a supporting plane meets a convex
  // polytope in a single face); separate pieces would give overlapping facet polygons.
  // Above, a thin (not sliver) triangle can tilt its plane past the tolerance and stay
  // apart: the larger group's plane, the better determined one, decides.
  auto on_plane = [&](const Group& g, const std::vector<int>& pts) {
    for (int q : pts)
      if (!(std::abs(g.n.dot(P[static_cast<std::size_t>(q)]) - g.b) <= plane_tol)) return false;
    return true;
  };
  std::sort(groups.begin(), groups.end(), [](const Group& x, const Group& y) { return x.area > y.area; });
  for (std::size_t i = 0; i < groups.size(); ++i)
    for (std::size_t j = groups.size(); j-- > i + 1;) {
      if (!(groups[i].n.dot(groups[j].n) > 0.0) || !on_plane(groups[i], groups[j].members)) continue;
      std::vector<int>& m = groups[i].members;
      m.insert(m.end(), groups[j].members.begin(), groups[j].members.end());
      std::sort(m.begin(), m.end());
      m.erase(std::unique(m.begin(), m.end()), m.end());
      groups.erase(groups.begin() + static_cast<std::ptrdiff_t>(j));
    }
  for (const Group& g : groups) {
    const Vec3& n = g.n;
    const double b = g.b;
    const std::vector<int>& members = g.members;
    // The facet polygon: the 2-D hull of its vertices in the plane (robust to
    // pinched boundaries of sliver-laden groups), counter-clockwise about n.
    const Vec3 e1 = n.unitOrthogonal(), e2 = n.cross(e1);
    std::vector<K::Point_2> pts2;
    for (int q : members)
      pts2.emplace_back(e1.dot(P[static_cast<std::size_t>(q)]), e2.dot(P[static_cast<std::size_t>(q)]));
    std::vector<std::size_t> idx(members.size()), hull2;
    std::iota(idx.begin(), idx.end(), 0);
    using Traits2 = CGAL::Convex_hull_traits_adapter_2<K, CGAL::Pointer_property_map<K::Point_2>::type>;
    CGAL::convex_hull_2(idx.begin(), idx.end(), std::back_inserter(hull2), Traits2(CGAL::make_property_map(pts2)));
    std::vector<int> loop;
    for (std::size_t c : hull2) loop.push_back(members[c]);
    loop = drop_collinear(std::move(loop), P);
    if (loop.size() < 3) continue;
    hrep.add(n, b);
    loops.push_back(std::move(loop));
  }
  assemble(poly, P, std::move(loops), hrep);
  // The toleranced facets must close up (Euler's formula); in degenerate symmetric or
  // nearly flat sets they may not, and then the exact faces of the hull decide.
  if (poly.vertices.cols() - static_cast<Eigen::Index>(poly.edges.size()) +
          static_cast<Eigen::Index>(poly.facets.size()) !=
      2)
    return exact_faces(P, tris, surface_edges, volume);
  return poly;
}

}  // namespace

namespace {

// The distinct points of a finite point set (NaN or infinity: invalid_argument).
std::vector<Vec3> hull_points(const Mat3X& points, const char* what) {
  for (Eigen::Index i = 0; i < points.cols(); ++i)
    if (!points.col(i).allFinite())
      throw std::invalid_argument(std::string(what) + ": points contain NaN or infinity; expected finite coordinates");
  return unique_points(points, kGeometryTolerance * points.cwiseAbs().maxCoeff());
}

}  // namespace

namespace {
// The power of two near the points' largest coordinate: hulls are built in units of it
// (exactly, as the scaling is by a power of two), so that no tolerance or intermediate
// product depends on the units of the input.
double point_scale(const Mat3X& points) {
  const double m = points.cwiseAbs().maxCoeff();
  if (!(m > 0.0) || !std::isfinite(m)) return 1.0;
  int e = 0;
  std::frexp(m, &e);
  return std::ldexp(1.0, e);
}
}  // namespace

Polytope convex_hull(const Mat3X& points) {
  if (points.cols() == 0) return Polytope{};
  const double s = point_scale(points);
  const std::vector<Vec3> P = hull_points(points / s, "convex_hull");
  const Frame f = affine_frame(P);
  return scaled(f.dim == 3 ? solid_polytope(P, f) : flat_polytope(P, f), s);
}

int affine_dimension(const Mat3X& points) {
  if (points.cols() == 0) return -1;
  return affine_frame(hull_points(points / point_scale(points), "affine_dimension")).dim;
}

double convex_hull_volume(const Mat3X& points) {
  if (points.cols() == 0) return 0.0;
  const double s = point_scale(points);
  const std::vector<Vec3> P = hull_points(points / s, "convex_hull_volume");
  if (affine_frame(P).dim < 3) return 0.0;
  return hull_surface(P).volume * s * s * s;  // 0 when CGAL finds the points flat
}

}  // namespace gtmr
