#include "gtmr/dynamics.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "generated_model.hpp"  // the one definition of the equations (cpp/nmpc/generate_model.py)
#include "gtmr/allocation.hpp"

namespace gtmr {

namespace {
// The generated model's work arrays, one set per thread (the plant steps every control
// interval: no allocation per call).
nmpc_detail::GeneratedModel& generated_model() {
  thread_local nmpc_detail::GeneratedModel model;
  return model;
}
}  // namespace

Body body_of(const Platform& p) {
  Body b;
  b.mass = p.mass;
  b.inertia = p.inertia;
  b.g = p.g;
  return b;
}

Mat3 euler_rotation(const Vec3& eta) { return rot_z(eta[2]) * rot_y(eta[1]) * rot_x(eta[0]); }

Mat3 euler_rate_matrix(const Vec3& eta) {
  const double cx = std::cos(eta[0]), sx = std::sin(eta[0]);
  const double cy = std::cos(eta[1]), sy = std::sin(eta[1]);
  Mat3 W;
  W << 1, 0, -sy, 0, cx, cy * sx, 0, -sx, cy * cx;
  return W;
}

Vec3 euler_rates(const Vec3& eta, const Vec3& omega) {
  // Closed-form inverse of (2.38).
  const double cx = std::cos(eta[0]), sx = std::sin(eta[0]);
  const double cy = std::cos(eta[1]), ty = std::tan(eta[1]);
  Mat3 Winv;
  Winv << 1, sx * ty, cx * ty, 0, cx, -sx, 0, sx / cy, cx / cy;
  return Winv * omega;
}

// The rigid body of docs/model.md section 6 is written once, in generate_model.py: the
// plant evaluates the same generated code the NMPC predicts with.
State state_derivative(const State& x, const Vec6& w, const Body& body, const Vec6& d) {
  State xd;
  generated_model().ode(x.data(), w.data(), nmpc_detail::model_params(body, 0.0, d), xd.data());
  return xd;
}

State rk4_step(const State& x, const Vec6& w, const Body& body, double dt, const Vec6& d) {
  State xn;
  generated_model().rk4(x.data(), w.data(), nmpc_detail::model_params(body, dt, d), xn.data());
  return xn;
}

State rest_state(const Vec3& position, const Vec3& eta) {
  State x = State::Zero();
  x.segment<3>(0) = position;
  x.segment<3>(3) = eta;
  return x;
}

double attitude_error(const Vec3& a, const Vec3& b) {
  const Mat3 E = euler_rotation(a).transpose() * euler_rotation(b);
  const double c = std::clamp(0.5 * (E.trace() - 1.0), -1.0, 1.0);
  // acos loses accuracy near 0; use the skew part there.
  const Vec3 s(E(2, 1) - E(1, 2), E(0, 2) - E(2, 0), E(1, 0) - E(0, 1));
  return std::atan2(0.5 * s.norm(), c);
}

Plant make_plant(const Platform& platform) {
  validate(platform);
  Plant p;
  p.body = body_of(platform);
  p.W = wrench_matrix(platform);
  p.u_max.resize(static_cast<Eigen::Index>(platform.rotors.size()));
  for (std::size_t i = 0; i < platform.rotors.size(); ++i)
    p.u_max[static_cast<Eigen::Index>(i)] = platform.rotors[i].u_max;
  p.failed.assign(platform.rotors.size(), false);
  return p;
}

namespace {
void require_size(const VecX& u, const Plant& p) {
  if (u.size() != p.W.cols()) {
    std::ostringstream os;
    os << "input size = " << u.size() << ": expected " << p.W.cols() << " (one per rotor)";
    throw std::invalid_argument(os.str());
  }
}
}  // namespace

VecX saturate(const Plant& p, const VecX& u) {
  require_size(u, p);
  VecX s(u.size());
  for (Eigen::Index i = 0; i < u.size(); ++i) {
    const bool dead = p.failed[static_cast<std::size_t>(i)];
    // NaN commands become 0, like a dead rotor, so that the plant never sees NaN.
    s[i] = (dead || !std::isfinite(u[i])) ? 0.0 : std::clamp(u[i], 0.0, p.u_max[i]);
  }
  return s;
}

State plant_step(const Plant& p, const State& x, const VecX& u, double dt, int substeps, const Vec6& d) {
  require_size(u, p);
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw std::invalid_argument("dt = " + std::to_string(dt) + ": expected a number > 0");
  if (substeps < 1)
    throw std::invalid_argument("substeps = " + std::to_string(substeps) + ": expected an integer >= 1");
  const Vec6 w = p.W * u;
  const double h = dt / substeps;
  State y = x;
  for (int i = 0; i < substeps; ++i) y = rk4_step(y, w, p.body, h, d);
  return y;
}

DisturbanceGenerator::DisturbanceGenerator(double force_std, double torque_std, std::uint64_t seed)
    : force_std_(force_std), torque_std_(torque_std), rng_(seed) {
  if (!(force_std >= 0.0) || !std::isfinite(force_std))
    throw std::invalid_argument("force_std = " + std::to_string(force_std) + ": expected a finite number >= 0");
  if (!(torque_std >= 0.0) || !std::isfinite(torque_std))
    throw std::invalid_argument("torque_std = " + std::to_string(torque_std) + ": expected a finite number >= 0");
}

Vec6 DisturbanceGenerator::next() {
  Vec6 d;
  for (int i = 0; i < 6; ++i) d[i] = (i < 3 ? force_std_ : torque_std_) * normal_(rng_);
  return d;
}

}  // namespace gtmr
