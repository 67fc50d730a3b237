// libFuzzer target for the C++ core: the bytes become a platform (rotor count,
// positions, axes, spins, coefficients, bounds, mass, inertia) and a point set;
// validation must either accept the platform or throw std::invalid_argument, and
// on valid platforms the zero-moment polytope, hover and tilt functions and the
// hull of the point set must run without crashing or producing NaN where defined.
//
//   cmake -S . -B build/fuzz -DCMAKE_CXX_COMPILER=clang++ -DGTMR_BUILD_FUZZ=ON
//   cmake --build build/fuzz --target fuzz_core && build/fuzz/tests/fuzz/fuzz_core -max_total_time=60
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <vector>

#include "gtmr/hover.hpp"
#include "gtmr/polytope.hpp"
#include "gtmr/report.hpp"
#include "gtmr/zero_moment.hpp"

namespace {

struct Bytes {
  const uint8_t* data;
  size_t size, pos = 0;
  double real() {  // any double, NaN and infinities included
    double v = 0.0;
    if (pos + sizeof v <= size) std::memcpy(&v, data + pos, sizeof v);
    pos += sizeof v;
    return v;
  }
  double bounded(double lo, double hi) {  // a finite value in [lo, hi]
    const uint8_t b = pos < size ? data[pos] : 0;
    ++pos;
    return lo + (hi - lo) * b / 255.0;
  }
  int small(int lo, int hi) { return lo + static_cast<int>(bounded(0, 1) * (hi - lo) + 0.5); }
};

}  // namespace

#define CHECK(cond)                                                                     \
  do {                                                                                  \
    if (!(cond)) {                                                                      \
      std::fprintf(stderr, "fuzz_core: check failed: %s (line %d)\n", #cond, __LINE__); \
      std::abort();                                                                     \
    }                                                                                   \
  } while (0)

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Bytes in{data, size};
  const bool raw = in.small(0, 3) == 0;  // a quarter of the inputs: arbitrary doubles, mostly invalid
  gtmr::Platform p;
  const int n = in.small(1, 9);
  for (int i = 0; i < n; ++i) {
    gtmr::Rotor r;
    for (int j = 0; j < 3; ++j) {
      r.position[j] = raw ? in.real() : in.bounded(-2, 2);
      r.axis[j] = raw ? in.real() : in.bounded(-1, 1);
    }
    r.spin = in.small(0, 1) ? 1 : -1;
    r.c_f = raw ? in.real() : in.bounded(0.01, 2);
    r.kappa = raw ? in.real() : in.bounded(0, 0.1);
    r.u_max = raw ? in.real() : in.bounded(0.01, 2);
    p.rotors.push_back(r);
  }
  p.mass = raw ? in.real() : in.bounded(0.01, 1);
  try {
    gtmr::validate(p);
  } catch (const std::invalid_argument&) {
    return 0;  // the accepted way to reject input
  }
  const std::vector<int> failed = n > 2 && in.small(0, 1) ? std::vector<int>{in.small(0, n - 1)} : std::vector<int>{};
  const gtmr::Polytope z0 = gtmr::zero_moment_polytope(p, failed);
  CHECK(z0.dimension >= 0 && std::isfinite(z0.volume) && z0.volume >= 0.0);
  const double fh = gtmr::hover_force(p);
  CHECK(std::isfinite(gtmr::hover_volume(z0, fh)) && std::isfinite(gtmr::cap_volume(z0, fh)));
  const gtmr::TiltLimits t = gtmr::tilt_limits(z0, fh, 8);
  CHECK(gtmr::level_hover(z0, fh) == !std::isnan(t.tilt_max));
  const double margin = gtmr::static_hover(p, failed).margin;  // -inf: no widening helps
  CHECK(std::isfinite(margin) || margin == -std::numeric_limits<double>::infinity());
  // A point set of its own: the hull must take any finite coordinates.
  const int m = in.small(0, 12);
  gtmr::Mat3X pts(3, m);
  for (int k = 0; k < m; ++k)
    for (int j = 0; j < 3; ++j) pts(j, k) = in.bounded(-1, 1) * (in.small(0, 1) ? 1.0 : 1e-9);
  const gtmr::Polytope h = gtmr::convex_hull(pts);
  CHECK(h.volume >= 0.0 && std::isfinite(h.volume));
  for (int k = 0; k < m; ++k) {
    if (getenv("FUZZ_DEBUG") && !(gtmr::max_violation(h, pts.col(k)) <= 1e-9)) {
      std::fprintf(stderr, "dim %d violation %g\n", h.dimension, gtmr::max_violation(h, pts.col(k)));
      for (int q = 0; q < m; ++q) std::fprintf(stderr, "[%.17g, %.17g, %.17g],\n", pts(0, q), pts(1, q), pts(2, q));
    }
    CHECK(gtmr::max_violation(h, pts.col(k)) <= 1e-9);
  }
  return 0;
}
