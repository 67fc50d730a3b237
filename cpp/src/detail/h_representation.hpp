// Internal: the one builder of H-representations { f : A f <= b } and of the edge list
// of a facet structure (docs/model.md section 3.2, "Polytope representation"), used by
// every source that makes a 3-D polytope: the convex hulls (flat and solid), the
// closed-form zonotope (section 3.1) and the solid slice image of Z0 (section 3.2).
// The inequalities keep the order in which they are added.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "gtmr/types.hpp"

namespace gtmr::detail {

class HalfSpaces {
 public:
  // a . f <= b; a is a unit normal (the caller's responsibility).
  void add(const Vec3& a, double b) {
    normals_.push_back(a);
    offsets_.push_back(b);
  }
  // The slab lo <= a . f <= hi: a . f <= hi, then -a . f <= -lo.
  void add_slab(const Vec3& a, double lo, double hi) {
    add(a, hi);
    add(-a, -lo);
  }
  // Whether a . f <= b is already present: a normal within 1e-12 of a (cosine) with an
  // offset within offset_tol of b.
  bool contains(const Vec3& a, double b, double offset_tol) const {
    for (std::size_t q = 0; q < normals_.size(); ++q)
      if (normals_[q].dot(a) > 1.0 - 1e-12 && std::abs(offsets_[q] - b) <= offset_tol) return true;
    return false;
  }
  std::size_t size() const { return normals_.size(); }
  void reserve(std::size_t count) {
    normals_.reserve(count);
    offsets_.reserve(count);
  }

  // The m x 3 normals and m offsets, in the order added.
  void write(MatX3& A, VecX& b) const {
    A.resize(static_cast<Eigen::Index>(normals_.size()), 3);
    b.resize(static_cast<Eigen::Index>(offsets_.size()));
    for (std::size_t q = 0; q < normals_.size(); ++q) {
      A.row(static_cast<Eigen::Index>(q)) = normals_[q].transpose();
      b[static_cast<Eigen::Index>(q)] = offsets_[q];
    }
  }

 private:
  std::vector<Vec3> normals_;
  std::vector<double> offsets_;
};

// The edges {min, max} of the facet loops, sorted and each once. A facet of two vertices
// (a segment) has one edge, not the loop a -> b -> a.
inline std::vector<std::array<int, 2>> facet_edges(const std::vector<std::vector<int>>& facets) {
  // Sorted as one 64-bit key each (min above max): the order of the pairs, compared once.
  thread_local std::vector<std::uint64_t> keys;
  keys.clear();
  for (const auto& f : facets)
    for (std::size_t k = 0; k < f.size(); ++k) {
      if (f.size() == 2 && k == 1) break;
      const int a = f[k], b = f[(k + 1) % f.size()];
      keys.push_back(static_cast<std::uint64_t>(static_cast<std::uint32_t>(std::min(a, b))) << 32 |
                     static_cast<std::uint32_t>(std::max(a, b)));
    }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  std::vector<std::array<int, 2>> edges(keys.size());
  for (std::size_t e = 0; e < keys.size(); ++e)
    edges[e] = {static_cast<int>(keys[e] >> 32), static_cast<int>(keys[e] & 0xffffffffu)};
  return edges;
}

}  // namespace gtmr::detail
