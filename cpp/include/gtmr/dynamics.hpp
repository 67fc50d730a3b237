// Rigid-body model of docs/model.md section 6 (thesis (2.31)-(2.40), (4.3)-(4.7)) and
// the simulated plant: RK4 at a fine step, rotor saturation and failures, and
// seeded random force/torque disturbances (thesis 4.2.2).
//
// The equations are written once, in cpp/nmpc/generate_model.py: state_derivative() and
// rk4_step() evaluate the CasADi-generated code the NMPC predicts with (so the plant and
// the prediction model cannot drift apart; the tests compare both with independent
// implementations). Part of the NMPC library (GTMR_BUILD_NMPC).
//
// State x = [p, eta, v, omega] (12): position [m] and velocity [m/s] in the
// world frame (z up), Euler angles eta = [phi, theta, psi] [rad] with
// R = Rz(psi) Ry(theta) Rx(phi), angular velocity omega [rad/s] in the body frame.
// The rotors act through the body wrench w = [F u; M u] (6).
#pragma once

#include <cstdint>
#include <random>
#include <vector>

#include "gtmr/platform.hpp"
#include "gtmr/types.hpp"

namespace gtmr {

constexpr int kStateSize = 12;
// Names of the state components, in order (also the Python STATE_NAMES).
inline constexpr const char* kStateNames[kStateSize] = {"x",  "y",  "z",  "phi", "theta", "psi",
                                                        "vx", "vy", "vz", "wx",  "wy",    "wz"};
using State = Eigen::Matrix<double, 12, 1>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

// Mass, inertia and gravity: the part of a Platform the rigid body needs.
struct Body {
  double mass = 1.0;                 // [kg]
  Mat3 inertia = default_inertia();  // [kg m^2]
  double g = 9.81;                   // [m/s^2]
};

Body body_of(const Platform& platform);

// R = Rz(psi) Ry(theta) Rx(phi), body to world.
Mat3 euler_rotation(const Vec3& eta);
// W(eta) of thesis (2.38): omega = W(eta) eta_dot.
Mat3 euler_rate_matrix(const Vec3& eta);
// eta_dot = W(eta)^-1 omega (singular at theta = +-90 deg, like every Euler chart).
Vec3 euler_rates(const Vec3& eta, const Vec3& omega);

// x_dot for the body wrench w = [f; tau] (body frame) and a disturbance
// d = [f_ext (world frame) [N]; tau_ext (body frame) [N m]].
State state_derivative(const State& x, const Vec6& wrench, const Body& body, const Vec6& disturbance = Vec6::Zero());

// One explicit RK4 step of length dt [s] with the wrench and disturbance held constant.
State rk4_step(const State& x, const Vec6& wrench, const Body& body, double dt, const Vec6& disturbance = Vec6::Zero());

// The state at rest at `position` with attitude `eta`.
State rest_state(const Vec3& position = Vec3::Zero(), const Vec3& eta = Vec3::Zero());

// Angle [rad] of the rotation between the attitudes eta_a and eta_b (geodesic on SO(3)).
double attitude_error(const Vec3& eta_a, const Vec3& eta_b);

// The simulated vehicle: allocation, input bounds and which rotors have failed.
struct Plant {
  Body body;
  Mat6X W;                   // wrench per unit input, [F; M]
  VecX u_max;                // per rotor
  std::vector<bool> failed;  // a failed rotor produces nothing, whatever it is commanded
};

Plant make_plant(const Platform& platform);

// The inputs the rotors actually produce: clamped to [0, u_max], 0 for failed rotors.
VecX saturate(const Plant& plant, const VecX& u);

// Advance the plant by dt [s] in `substeps` RK4 steps, the (already saturated)
// input and the disturbance held constant. Throws std::invalid_argument on bad sizes.
State plant_step(const Plant& plant, const State& x, const VecX& u, double dt, int substeps,
                 const Vec6& disturbance = Vec6::Zero());

// Seeded Gaussian disturbances: each call draws f_ext ~ N(0, force_std^2 I3) [N] (world
// frame) and tau_ext ~ N(0, torque_std^2 I3) [N m] (body frame). The same seed gives the
// same sequence on every run.
class DisturbanceGenerator {
 public:
  DisturbanceGenerator(double force_std, double torque_std, std::uint64_t seed);
  Vec6 next();

 private:
  double force_std_, torque_std_;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_{0.0, 1.0};
};

}  // namespace gtmr
