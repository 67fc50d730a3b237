#include "gtmr/platform.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Eigenvalues>

#include "detail/invalid_argument.hpp"

namespace gtmr {

Mat3 rot_x(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 R;
  R << 1, 0, 0, 0, c, -s, 0, s, c;
  return R;
}

Mat3 rot_y(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 R;
  R << c, 0, s, 0, 1, 0, -s, 0, c;
  return R;
}

Mat3 rot_z(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Mat3 R;
  R << c, -s, 0, s, c, 0, 0, 0, 1;
  return R;
}


void require_finite(double value, const std::string& name) {
  if (!std::isfinite(value)) detail::invalid(name, detail::number_text(value), "a finite number");
}

void require_positive(double value, const std::string& name) {
  require_finite(value, name);
  if (!(value > 0.0)) detail::invalid(name, detail::number_text(value), "a number > 0");
}

void validate(const Platform& p) {
  if (p.rotors.empty()) detail::invalid("n", "0", "at least 1 rotor");
  for (std::size_t k = 0; k < p.rotors.size(); ++k) {
    const Rotor& r = p.rotors[k];
    // Names are built only on failure: validation runs on every call of the hot paths.
    auto name = [k](const std::string& field) { return "rotor " + std::to_string(k + 1) + " " + field; };
    for (int j = 0; j < 3; ++j) {
      if (!std::isfinite(r.position[j])) require_finite(r.position[j], name("position[" + std::to_string(j) + "]"));
      if (!std::isfinite(r.axis[j])) require_finite(r.axis[j], name("axis[" + std::to_string(j) + "]"));
    }
    if (!(r.axis.norm() > 0.0)) detail::invalid(name("axis"), "[0, 0, 0]", "a non-zero vector");
    if (r.spin != 1 && r.spin != -1) detail::invalid(name("spin"), std::to_string(r.spin), "+1 (clockwise) or -1 (counter-clockwise)");
    if (!(std::isfinite(r.c_f) && r.c_f > 0.0)) require_positive(r.c_f, name("c_f"));
    if (!std::isfinite(r.kappa)) require_finite(r.kappa, name("kappa"));
    if (r.kappa < 0.0) detail::invalid(name("kappa"), detail::number_text(r.kappa), "kappa >= 0");
    if (!(std::isfinite(r.u_max) && r.u_max > 0.0)) require_positive(r.u_max, name("u_max"));
  }
  require_positive(p.mass, "mass");
  require_positive(p.g, "g");
  double force = 0.0, length = 0.0;
  for (const Rotor& r : p.rotors) {
    force = std::max(force, r.c_f * r.u_max);
    length = std::max({length, r.position.stableNorm(), r.kappa / r.c_f});
  }
  const std::string range = detail::number_text(kMinScale) + ".." + detail::number_text(kMaxScale);
  if (!(force >= kMinScale && force <= kMaxScale))
    detail::invalid("force scale max c_f u_max", detail::number_text(force), range + " N");
  if (!(length == 0.0 || (length >= kMinScale && length <= kMaxScale)))
    detail::invalid("length scale max(|position|, kappa / c_f)", detail::number_text(length), "0 or " + range + " m");
  if (!p.inertia.allFinite())
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) require_finite(p.inertia(i, j), "inertia[" + std::to_string(i) + "][" + std::to_string(j) + "]");
  const double scale = p.inertia.cwiseAbs().maxCoeff();
  if (!((p.inertia - p.inertia.transpose()).cwiseAbs().maxCoeff() <= 1e-12 * scale))
    detail::invalid("inertia", "a non-symmetric matrix", "a symmetric positive definite 3x3 matrix");
  // Positive definite: Cholesky succeeds (cheaper than eigenvalues on the hot path).
  if (Eigen::LLT<Mat3>(p.inertia).info() != Eigen::Success) {
    const Eigen::SelfAdjointEigenSolver<Mat3> eig(p.inertia, Eigen::EigenvaluesOnly);
    detail::invalid("inertia", "a matrix with smallest eigenvalue " + detail::number_text(eig.eigenvalues().minCoeff()),
         "a symmetric positive definite 3x3 matrix");
  }
}

Platform make_gtmr(const GtmrSpec& s) {
  if (s.n < 1) detail::invalid("n", std::to_string(s.n), "n >= 1");
  require_finite(s.alpha, "alpha");
  require_finite(s.beta, "beta");
  require_finite(s.arm_length, "arm_length");
  if (s.arm_length < 0.0) detail::invalid("arm_length", detail::number_text(s.arm_length), "arm_length >= 0");
  require_positive(s.c_f, "c_f");
  require_finite(s.kappa, "kappa");
  if (s.kappa < 0.0) detail::invalid("kappa", detail::number_text(s.kappa), "kappa >= 0");
  require_positive(s.u_max, "u_max");
  require_positive(s.g, "g");

  Platform p;
  p.rotors.resize(static_cast<std::size_t>(s.n));
  for (int i = 1; i <= s.n; ++i) {
    const double gamma = (i - 1) * 2.0 * M_PI / s.n;
    const double sign = (i % 2 == 0) ? 1.0 : -1.0;  // (-1)^i
    Rotor& r = p.rotors[static_cast<std::size_t>(i - 1)];
    const Mat3 Rz = rot_z(gamma);
    r.position = Rz * (s.arm_length * Vec3::UnitX());
    r.axis = Rz * rot_y(s.beta) * rot_x(sign * s.alpha) * Vec3::UnitZ();
    r.spin = (i % 2 == 1) ? 1 : -1;  // (-1)^(i+1): rotor 1 clockwise
    r.c_f = s.c_f;
    r.kappa = s.kappa;
    r.u_max = s.u_max;
  }
  p.g = s.g;
  p.inertia = s.inertia;
  if (std::isnan(s.mass)) {
    require_positive(s.thrust_to_weight, "thrust_to_weight");
    p.mass = max_total_thrust(p) / (s.thrust_to_weight * s.g);
  } else {
    p.mass = s.mass;
  }
  validate(p);
  return p;
}

namespace {
// The power of two 2^e with x = m 2^e, m in [0.5, 1): dividing by it is exact.
double binary_scale(double x) {
  int e = 0;
  std::frexp(x, &e);
  return std::ldexp(1.0, e);
}
}  // namespace

PlatformScales platform_scales(const Platform& p) {
  double force = 0.0, length = 0.0, input = 0.0;
  for (const Rotor& r : p.rotors) {
    force = std::max(force, r.c_f * r.u_max);
    length = std::max({length, r.position.stableNorm(), r.kappa / r.c_f});
    input = std::max(input, r.u_max);
  }
  // Powers of two, so that normalizing and rescaling add no rounding at all.
  return {force > 0.0 ? binary_scale(force) : 1.0, length > 0.0 ? binary_scale(length) : 1.0,
          input > 0.0 ? binary_scale(input) : 1.0};
}

Platform normalized(const Platform& p, const PlatformScales& s) {
  Platform q = p;
  for (Rotor& r : q.rotors) {
    r.position /= s.length;
    r.u_max /= s.input;
    r.c_f *= s.input / s.force;
    r.kappa *= s.input / (s.force * s.length);
  }
  q.mass = p.mass / s.force;
  return q;
}

Mat3X unit_axes(const Platform& p) {
  Mat3X Z(3, static_cast<Eigen::Index>(p.rotors.size()));
  // stableNormalized: an axis like [0, 0, 1e200] must not overflow to a zero vector.
  for (std::size_t i = 0; i < p.rotors.size(); ++i) Z.col(static_cast<Eigen::Index>(i)) = p.rotors[i].axis.stableNormalized();
  return Z;
}

double max_total_thrust(const Platform& p) {
  double sum = 0.0;
  for (const Rotor& r : p.rotors) sum += r.c_f * r.u_max;
  return sum;
}

Platform without_rotors(const Platform& p, const std::vector<int>& removed) {
  const int n = static_cast<int>(p.rotors.size());
  std::vector<char> drop(p.rotors.size(), 0);
  for (int i : removed) {
    if (i < 0 || i >= n) detail::invalid("removed rotor", std::to_string(i), "a rotor index in 0.." + std::to_string(n - 1));
    drop[static_cast<std::size_t>(i)] = 1;
  }
  Platform q = p;
  q.rotors.clear();
  for (std::size_t i = 0; i < p.rotors.size(); ++i)
    if (!drop[i]) q.rotors.push_back(p.rotors[i]);
  return q;
}

Platform rotated(const Platform& p, const Mat3& R) {
  Platform q = p;
  for (Rotor& r : q.rotors) {
    r.position = R * r.position;
    r.axis = R * r.axis;
  }
  q.inertia = R * p.inertia * R.transpose();
  return q;
}

}  // namespace gtmr
