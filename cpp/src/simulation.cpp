#include "gtmr/simulation.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "detail/invalid_argument.hpp"
#include "detail/option_table.hpp"
#include "gtmr/allocation.hpp"
#include "gtmr/hover.hpp"
#include "gtmr/interrupt.hpp"
#include "gtmr/polytope.hpp"
#include "gtmr/zero_moment.hpp"

namespace gtmr {

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

const OptionLimits& simulation_option_limits() {
  using namespace detail;
  static const OptionLimits table = [] {
    OptionLimits t = {
        finite("position_reference", "m", "(3,) position to reach, world frame"),
        finite("attitude_reference", "rad", "(3,) eta_ref = [phi, theta, psi] to hold"),
        euler_pitch("attitude_reference[theta]"),
        finite("initial_state", "", "(12,) [p (m), eta (rad), v (m/s), omega (rad/s)]"),
        euler_pitch("initial_state[theta]"),
        positive("duration", "s", "simulated time (at most 1e7 control steps)"),
        integer_in("plant_substeps", 1, 1000, "", "plant RK4 steps per control interval"),
        nonnegative("force_noise", "N", "std of each world-frame disturbance force component"),
        nonnegative("torque_noise", "N m", "std of each body-frame disturbance torque component"),
        integer_in("failed_rotor", -1, kNoBound, "", "0-based rotor that fails (-1: none), at most n - 1"),
        nonnegative("failure_time", "s", "when the rotor fails"),
        positive("position_tolerance", "m", "'reached': |p - p_ref| within it"),
        positive("attitude_tolerance", "rad", "'reached': attitude error within it"),
        nonnegative("settle_time", "s", "the errors must stay within tolerance over the last settle_time"),
    };
    return t;
  }();
  return table;
}

void validate(const SimulationOptions& o, const Platform& platform) {
  validate(platform);
  validate(o.nmpc);
  const OptionLimits& t = simulation_option_limits();
  auto limit = [&t](const char* name) -> const OptionLimit& { return find_limit(t, name); };
  const int n = static_cast<int>(platform.rotors.size());
  // The static prediction beside every run and the retargeting after a failure compute Z0.
  check_analysis_rotors(n);
  check(limit("duration"), o.duration);
  if (o.duration / o.nmpc.dt > 1e7)
    detail::invalid("duration / dt", detail::number_text(o.duration / o.nmpc.dt), "at most 1e7 control steps");
  check(limit("plant_substeps"), o.plant_substeps);
  check(limit("force_noise"), o.force_noise);
  check(limit("torque_noise"), o.torque_noise);
  OptionLimit failed = limit("failed_rotor");  // its upper end is the platform's
  failed.max = n - 1;
  failed.expected = "-1 (none) or a rotor index in 0.." + std::to_string(n - 1);
  check(failed, o.failed_rotor);
  check(limit("failure_time"), o.failure_time);
  check(limit("position_tolerance"), o.position_tolerance);
  check(limit("attitude_tolerance"), o.attitude_tolerance);
  check(limit("settle_time"), o.settle_time);
  for (int i = 0; i < 12; ++i)
    check(limit("initial_state"), o.initial_state[i], std::string("initial_state[") + kStateNames[i] + "]");
  check(limit("initial_state[theta]"), o.initial_state[4]);
  for (int i = 0; i < 3; ++i) {
    check(limit("position_reference"), o.position_reference[i],
          std::string("position_reference[") + kStateNames[i] + "]");
    check(limit("attitude_reference"), o.attitude_reference[i],
          std::string("attitude_reference[") + kStateNames[3 + i] + "]");
  }
  check(limit("attitude_reference[theta]"), o.attitude_reference[1]);
}

Vec3 hover_attitude(const Vec3& direction, double psi) {
  const Vec3 d = direction.normalized();
  return Vec3(std::atan2(d[1], d[2]), -std::asin(std::clamp(d[0], -1.0, 1.0)), psi);
}

namespace {

// The attitude reference after the controller learns that `rotor` failed.
Vec3 retarget_attitude(const Platform& platform, int rotor, const Vec3& eta_ref, bool& changed) {
  changed = false;
  const Polytope z0 = zero_moment_polytope(platform, {rotor});
  const double fh = platform.mass * platform.g;
  const Vec3 f = fh * euler_rotation(eta_ref).transpose() * Vec3::UnitZ();
  if (z0.dimension >= 0 && contains(z0, f, 1e-9 * fh)) return eta_ref;  // flat Z0 included
  const StaticHover h = static_hover(platform, {rotor});
  if (!h.hoverable) return eta_ref;  // nothing better to aim for
  changed = true;
  return hover_attitude(h.direction, eta_ref[2]);
}

double quantile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

}  // namespace

SimulationResult simulate(const Platform& platform, const SimulationOptions& o, const SimulationProgress& progress) {
  validate(o, platform);
  const double dt = o.nmpc.dt;
  const int n = static_cast<int>(platform.rotors.size());
  const auto K = static_cast<Eigen::Index>(std::max(1.0, std::ceil(o.duration / dt - 1e-9)));

  Plant plant = make_plant(platform);
  const Allocation healthy = allocation(platform);
  NmpcSolver solver(platform, o.nmpc);
  solver.set_reference(o.position_reference, o.attitude_reference);
  solver.initialize(o.initial_state);
  DisturbanceGenerator disturbances(o.force_noise, o.torque_noise, o.seed);
  // Decided before the loop, so that the geometry does not count as solver time.
  bool retarget = false;
  Vec3 eta_after = o.attitude_reference;
  if (o.failed_rotor >= 0 && o.failure_known && o.failure_retarget)
    eta_after = retarget_attitude(platform, o.failed_rotor, o.attitude_reference, retarget);
  Vec3 eta_ref = o.attitude_reference;

  SimulationResult res;
  res.time.resize(K);
  res.states.resize(K, kStateSize);
  res.inputs.resize(K, n);
  res.wrench.resize(K, 6);
  res.moment_norm.resize(K);
  res.solve_time.resize(K);
  res.status.resize(K);
  res.qp_iterations.resize(K);
  res.hover_input = solver.hover_input();
  SimulationSummary& S = res.summary;

  State x = o.initial_state;
  VecX last_u = saturate(plant, res.hover_input);
  bool failure_applied = false;
  Eigen::Index rows = 0;
  auto record = [&](Eigen::Index k, const VecX& u, double t_solve, const StepReport& rep) {
    res.time[k] = static_cast<double>(k) * dt;
    res.states.row(k) = x.transpose();
    res.inputs.row(k) = u.transpose();
    res.wrench.row(k) = (plant.W * u).transpose();
    res.moment_norm[k] = (plant.W.bottomRows<3>() * u).norm();
    res.solve_time[k] = t_solve;
    res.status[k] = rep.status;
    res.qp_iterations[k] = rep.qp_iterations;
    rows = k + 1;
  };

  for (Eigen::Index k = 0; k < K; ++k) {
    poll_interrupt(kInterruptBudget / 8);  // a step (NMPC solve and plant): about 0.1 ms
    const double t = static_cast<double>(k) * dt;
    if (o.failed_rotor >= 0 && !failure_applied && t >= o.failure_time - 1e-12) {
      failure_applied = true;
      plant.failed[static_cast<std::size_t>(o.failed_rotor)] = true;
      if (o.failure_known) {
        eta_ref = eta_after;
        solver = NmpcSolver(platform, o.nmpc, {o.failed_rotor});
        solver.set_reference(o.position_reference, eta_ref);
        solver.initialize(x);
      }
    }
    const auto t0 = std::chrono::steady_clock::now();
    StepReport rep;
    int qp_iter = 0;
    for (int it = 0; it < o.nmpc.sqp_iterations; ++it) {
      solver.prepare();
      rep = solver.feedback(x);
      qp_iter += rep.qp_iterations;
      if (!rep.ok) break;
    }
    rep.qp_iterations = qp_iter;
    const double t_solve = seconds_since(t0);
    if (!rep.ok) {
      record(k, last_u, t_solve, rep);
      S.failed = true;
      S.failure_status = rep.status;
      S.failure_time = t;
      std::ostringstream os;
      os << "HPIPM status " << rep.status << " (" << qp_status_name(rep.status) << ") at t = " << t << " s after "
         << rep.qp_iterations << " QP iterations, residual " << rep.qp_residual;
      S.message = os.str();
      break;
    }
    const VecX u = saturate(plant, solver.input());
    const State x_next = plant_step(plant, x, u, dt, o.plant_substeps, disturbances.next());
    record(k, u, t_solve, rep);
    last_u = u;
    if (!x_next.allFinite() || std::abs(x_next[4]) >= 0.5 * M_PI - 1e-3) {
      S.failed = true;
      S.failure_status = rep.status;
      S.failure_time = t + dt;
      S.message = "the vehicle left the Euler chart (|theta| reached 90 deg) or diverged at t = " +
                  detail::number_text(t + dt) + " s";
      break;
    }
    x = x_next;
    solver.shift();
    if (progress && ((k + 1) % kProgressInterval == 0 || k + 1 == K) &&
        !progress(static_cast<int>(k + 1), static_cast<int>(K))) {
      S.interrupted = true;
      S.message = "interrupted at t = " + detail::number_text(static_cast<double>(k + 1) * dt) + " s";
      break;
    }
  }

  // Trim to the rows written.
  res.time.conservativeResize(rows);
  res.states.conservativeResize(rows, kStateSize);
  res.inputs.conservativeResize(rows, n);
  res.wrench.conservativeResize(rows, 6);
  res.moment_norm.conservativeResize(rows);
  res.solve_time.conservativeResize(rows);
  res.status.conservativeResize(rows);
  res.qp_iterations.conservativeResize(rows);
  res.final_state = x;

  // Summary.
  S.steps = static_cast<int>(rows);
  S.final_position_error = (x.segment<3>(0) - o.position_reference).norm();
  S.attitude_reference = eta_ref;
  S.retargeted = retarget && eta_ref != o.attitude_reference;
  S.final_attitude_error = attitude_error(x.segment<3>(3), eta_ref);
  const double t_end = static_cast<double>(rows) * dt;
  bool within = !S.failed;
  std::vector<double> times;
  Eigen::Index saturated = 0;
  for (Eigen::Index k = 0; k < rows; ++k) {
    const State xk = res.states.row(k).transpose();
    if (res.time[k] >= t_end - o.settle_time - 1e-12) {
      within = within && (xk.segment<3>(0) - o.position_reference).norm() <= o.position_tolerance &&
               attitude_error(xk.segment<3>(3), eta_ref) <= o.attitude_tolerance;
    }
    const bool failed_row = S.failed && k == rows - 1;
    if (failed_row) continue;
    times.push_back(res.solve_time[k]);
    bool sat = false;
    for (int i = 0; i < n; ++i) {
      const bool dead = o.failed_rotor == i && res.time[k] >= o.failure_time - 1e-12;
      const double tol = 1e-6 * plant.u_max[i];
      if (!dead && (res.inputs(k, i) <= tol || res.inputs(k, i) >= plant.u_max[i] - tol)) sat = true;
    }
    saturated += sat ? 1 : 0;
    S.peak_moment = std::max(S.peak_moment, res.moment_norm[k]);
    if (healthy.A.cols() > 0)
      S.peak_zero_moment_residual = std::max(
          S.peak_zero_moment_residual, (healthy.A.transpose() * res.inputs.row(k).transpose()).cwiseAbs().maxCoeff());
  }
  S.reached = within && !S.interrupted && S.final_position_error <= o.position_tolerance &&
              S.final_attitude_error <= o.attitude_tolerance;
  S.saturation_fraction = times.empty() ? 0.0 : static_cast<double>(saturated) / static_cast<double>(times.size());
  S.solve_time_median = quantile(times, 0.5);
  S.solve_time_p99 = quantile(times, 0.99);
  S.solve_time_max = times.empty() ? 0.0 : *std::max_element(times.begin(), times.end());
  return res;
}

}  // namespace gtmr
