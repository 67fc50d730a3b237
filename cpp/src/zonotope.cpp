#include "gtmr/zonotope.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include <Eigen/LU>

#include "detail/h_representation.hpp"
#include "detail/subsets.hpp"
#include "gtmr/allocation.hpp"

namespace gtmr {

double zonotope_volume(const MatX& G) {
  const int d = static_cast<int>(G.rows()), n = static_cast<int>(G.cols());
  if (d == 0 || n < d) return 0.0;
  double vol = 0.0;
  if (d == 3) {
    for (int i = 0; i < n; ++i)
      for (int j = i + 1; j < n; ++j) {
        const Vec3 cij = G.col(i).head<3>().cross(G.col(j).head<3>());
        for (int k = j + 1; k < n; ++k) vol += std::abs(cij.dot(G.col(k).head<3>()));
      }
    return vol;
  }
  if (d == 6) {  // the wrench zonotope: fixed-size factors, no allocation per subset
    using Mat6 = Eigen::Matrix<double, 6, 6>;
    Mat6 S;
    Eigen::PartialPivLU<Mat6> lu;
    detail::for_each_subset(n, d, [&](const std::vector<int>& idx) {
      for (int c = 0; c < d; ++c) S.col(c) = G.col(idx[static_cast<std::size_t>(c)]);
      vol += std::abs(lu.compute(S).determinant());
    });
    return vol;
  }
  MatX S(d, d);
  Eigen::PartialPivLU<MatX> lu(d);
  detail::for_each_subset(n, d, [&](const std::vector<int>& idx) {
    for (int c = 0; c < d; ++c) S.col(c) = G.col(idx[static_cast<std::size_t>(c)]);
    vol += std::abs(lu.compute(S).determinant());
  });
  return vol;
}

namespace {

struct VertexTable {
  std::map<std::vector<signed char>, int> index;
  std::vector<Vec3> points;
  int add(const std::vector<signed char>& eps, const Vec3& center, const std::vector<Vec3>& H) {
    auto it = index.find(eps);
    if (it != index.end()) return it->second;
    Vec3 v = center;
    for (std::size_t k = 0; k < H.size(); ++k) v += eps[k] * H[k];
    const int id = static_cast<int>(points.size());
    index.emplace(eps, id);
    points.push_back(v);
    return id;
  }
};

// Walks the zonogon of the generators `members` (coplanar, normal `nrm`)
// counter-clockwise around `nrm`, starting from the sign vector `eps` (entries of
// non-members already set). Returns the vertex indices.
std::vector<int> zonogon(const Vec3& nrm, const std::vector<int>& members, std::vector<signed char> eps,
                         const Vec3& center, const std::vector<Vec3>& H, VertexTable& table) {
  const Vec3 e1 = H[static_cast<std::size_t>(members.front())].normalized();
  const Vec3 e2 = nrm.cross(e1);
  struct Item {
    double angle;
    int k;
    signed char flip;
  };
  std::vector<Item> items;
  for (int k : members) {
    const Vec3& h = H[static_cast<std::size_t>(k)];
    double a = std::atan2(h.dot(e2), h.dot(e1));
    signed char f = 1;
    if (a < 0.0) {
      a += M_PI;
      f = -1;
    }
    if (a >= M_PI) a -= M_PI;
    items.push_back({a, k, f});
  }
  std::sort(items.begin(), items.end(), [](const Item& x, const Item& y) { return x.angle < y.angle; });
  for (const Item& it : items) eps[static_cast<std::size_t>(it.k)] = static_cast<signed char>(-it.flip);
  std::vector<int> out;
  out.push_back(table.add(eps, center, H));
  for (const Item& it : items) {
    eps[static_cast<std::size_t>(it.k)] = it.flip;
    out.push_back(table.add(eps, center, H));
  }
  for (std::size_t j = 0; j + 1 < items.size(); ++j) {
    eps[static_cast<std::size_t>(items[j].k)] = static_cast<signed char>(-items[j].flip);
    out.push_back(table.add(eps, center, H));
  }
  return out;
}

}  // namespace

Zonotope3 zonotope3(const Mat3X& G) {
  Zonotope3 z;
  double scale = 0.0;
  for (Eigen::Index i = 0; i < G.cols(); ++i) scale = std::max(scale, G.col(i).norm());
  // Centred form: Z = c + sum_k [-1, 1] H_k with H = G / 2; parallel generators merge.
  Vec3 center = Vec3::Zero();
  std::vector<Vec3> H;
  for (Eigen::Index i = 0; i < G.cols(); ++i) {
    const Vec3 h = 0.5 * G.col(i);
    center += h;
    if (!(h.norm() > kRankTolerance * 0.5 * scale)) continue;
    bool merged = false;
    for (Vec3& e : H) {
      if (h.cross(e).norm() <= kRankTolerance * h.norm() * e.norm()) {
        e += (h.dot(e) > 0.0 ? h : Vec3(-h));
        merged = true;
        break;
      }
    }
    if (!merged) H.push_back(h);
  }
  const int m = static_cast<int>(H.size());
  MatX Hm(3, m);
  for (int k = 0; k < m; ++k) Hm.col(k) = H[static_cast<std::size_t>(k)];
  z.dimension = m == 0 ? 0 : numerical_rank(Hm);

  VertexTable table;
  detail::HalfSpaces hrep;
  auto support = [&](const Vec3& a) {
    double s = a.dot(center);
    for (const Vec3& h : H) s += std::abs(a.dot(h));
    return s;
  };

  if (z.dimension == 0) {
    table.points.push_back(center);
    for (int j = 0; j < 3; ++j) hrep.add_slab(Vec3::Unit(j), center[j], center[j]);
  } else if (z.dimension == 1) {
    const Vec3 u = H[0].normalized();
    table.points.push_back(center - H[0]);
    table.points.push_back(center + H[0]);
    Vec3 p1 = u.unitOrthogonal(), p2 = u.cross(p1);
    for (const Vec3& a : {u, Vec3(-u), p1, Vec3(-p1), p2, Vec3(-p2)}) hrep.add(a, support(a));
    z.facets.push_back({0, 1});
  } else {
    // Plane or facet normals from pairs of non-parallel generators.
    for (int i = 0; i < m; ++i)
      for (int j = i + 1; j < m; ++j) {
        Vec3 nrm = H[static_cast<std::size_t>(i)].cross(H[static_cast<std::size_t>(j)]);
        if (!(nrm.norm() > 0.0)) continue;
        nrm.normalize();
        std::vector<int> members;
        for (int k = 0; k < m; ++k)
          if (std::abs(nrm.dot(H[static_cast<std::size_t>(k)])) <=
              kRankTolerance * H[static_cast<std::size_t>(k)].norm())
            members.push_back(k);
        // Each plane once: from the pair of its two smallest members.
        if (members.size() < 2 || members[0] != i || members[1] != j) continue;
        for (int side : {1, -1}) {
          const Vec3 a = side * nrm;
          std::vector<signed char> eps(static_cast<std::size_t>(m), 0);
          for (int k = 0; k < m; ++k)
            eps[static_cast<std::size_t>(k)] = a.dot(H[static_cast<std::size_t>(k)]) > 0.0 ? 1 : -1;
          if (z.dimension == 3) {
            hrep.add(a, support(a));
            z.facets.push_back(zonogon(a, members, eps, center, H, table));
          } else {
            hrep.add(a, a.dot(center));
            if (side == 1) z.facets.push_back(zonogon(a, members, eps, center, H, table));
          }
        }
        if (z.dimension == 2) {
          // In-plane edge normals, both signs.
          for (int k = 0; k < m; ++k) {
            const Vec3 e = nrm.cross(H[static_cast<std::size_t>(k)]).normalized();
            hrep.add(e, support(e));
            hrep.add(-e, support(-e));
          }
          break;
        }
      }
  }

  z.vertices.resize(3, static_cast<Eigen::Index>(table.points.size()));
  for (std::size_t i = 0; i < table.points.size(); ++i) z.vertices.col(static_cast<Eigen::Index>(i)) = table.points[i];
  hrep.write(z.A, z.b);
  return z;
}

}  // namespace gtmr
