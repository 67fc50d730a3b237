// The closed-loop simulation of docs/model.md section 7: the NMPC (nmpc.hpp) flies the
// plant (dynamics.hpp) from an initial state to a reference, with saturation, seeded
// disturbances and an optional rotor failure, and reports time series and a summary.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "gtmr/dynamics.hpp"
#include "gtmr/nmpc.hpp"
#include "gtmr/option_limits.hpp"
#include "gtmr/platform.hpp"
#include "gtmr/types.hpp"

namespace gtmr {

struct SimulationOptions {
  NmpcOptions nmpc;
  Vec3 position_reference = Vec3::Zero();  // [m]
  Vec3 attitude_reference = Vec3::Zero();  // eta_ref [rad]
  State initial_state = State::Zero();     // rest at the origin, level
  double duration = 5.0;                   // [s]
  int plant_substeps = 4;                  // plant RK4 steps per control interval
  double force_noise = 0.0;                // std of each world-frame force component [N]
  double torque_noise = 0.0;               // std of each body-frame torque component [N m]
  std::uint64_t seed = 0;
  int failed_rotor = -1;       // 0-based; -1 = none
  double failure_time = 0.0;   // [s]
  bool failure_known = false;  // the controller learns of the failure at failure_time
  // When the controller knows of the failure and the reference attitude is no longer a
  // static hover (f_h R_ref^T e3 outside the failed platform's Z0), hold the most robust
  // hover attitude instead (static_hover's direction, the reference yaw kept).
  bool failure_retarget = true;
  double position_tolerance = 0.05;                  // [m], "reference reached"
  double attitude_tolerance = 0.034906585039886591;  // [rad] (2 deg)
  double settle_time = 0.5;                          // [s] the errors must stay within tolerance over the end
};

// The accepted values of the SimulationOptions fields (option_limits.hpp); vectors are
// limited per component, "initial_state[theta]" and "attitude_reference[theta]" add the
// Euler chart, and failed_rotor's upper end is the platform's n - 1.
const OptionLimits& simulation_option_limits();

// Throws std::invalid_argument naming the first invalid field and its accepted range
// (simulation_option_limits(); also duration / dt <= 1e7 steps), after validating the
// platform and options.nmpc.
void validate(const SimulationOptions& options, const Platform& platform);

// The attitude with yaw psi whose hover force R^T e3 points along the body direction d
// (phi = atan2(d_y, d_z), theta = -asin(d_x) for a unit d).
Vec3 hover_attitude(const Vec3& direction, double psi);

struct SimulationSummary {
  int steps = 0;
  bool failed = false;
  int failure_status = kQpSuccess;         // HPIPM status of the failed step
  double failure_time = 0.0;               // [s]
  std::string message;                     // empty, or why the run stopped
  bool interrupted = false;                // the progress callback asked to stop
  double final_position_error = 0.0;       // |p - p_ref| at the end [m]
  double final_attitude_error = 0.0;       // attitude_error(eta, attitude_reference) at the end [rad]
  bool reached = false;                    // within tolerance over the last settle_time and not failed
  Vec3 attitude_reference = Vec3::Zero();  // in force at the end (after a failure retarget) [rad]
  bool retargeted = false;                 // the attitude reference was changed after a known failure
  double saturation_fraction = 0.0;        // share of steps with a working rotor at 0 or u_max
  double peak_moment = 0.0;                // max |M u| over the applied inputs [N m]
  double peak_zero_moment_residual = 0.0;  // max |A^T u|_inf over the applied inputs
  double solve_time_median = 0.0;          // [s] prepare + feedback per step
  double solve_time_p99 = 0.0;             // [s]
  double solve_time_max = 0.0;             // [s]
};

// Time series, one row per control step k (time k dt): the measured state, the input the
// rotors produced over [k dt, (k+1) dt) (after saturation and failures), its body wrench,
// |M u|, the solver time and HPIPM status. When a step fails, its row holds the state, the
// status and the last applied input, and the run stops there; nothing is ever NaN.
struct SimulationResult {
  VecX time;                      // [s]
  MatX states;                    // K x 12
  MatX inputs;                    // K x n
  MatX wrench;                    // K x 6, body frame [N, N m]
  VecX moment_norm;               // K, |M u| [N m]
  VecX solve_time;                // K, [s]
  Eigen::VectorXi status;         // K, HPIPM status
  Eigen::VectorXi qp_iterations;  // K
  State final_state;              // after the last step
  VecX hover_input;               // n, for the reference at the start
  SimulationSummary summary;
};

// Called every kProgressInterval steps and after the last one with (steps done, steps
// in total); returning false stops the run (summary.interrupted).
using SimulationProgress = std::function<bool(int done, int total)>;
constexpr int kProgressInterval = 100;

// Fly the platform from options.initial_state to the reference. Throws
// std::invalid_argument on invalid options; solver failures are reported in the summary.
SimulationResult simulate(const Platform& platform, const SimulationOptions& options,
                          const SimulationProgress& progress = {});

}  // namespace gtmr
