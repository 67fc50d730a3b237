// One Report with every metric of the registry (metrics.hpp, docs/model.md section
// 10), named as there, in SI units and radians, plus the objects behind them
// (polytopes, tilt curve, failure table, hover inputs).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "gtmr/allocation.hpp"
#include "gtmr/failure.hpp"
#include "gtmr/metrics.hpp"
#include "gtmr/platform.hpp"
#include "gtmr/polytope.hpp"
#include "gtmr/zonotope.hpp"

namespace gtmr {

struct ReportOptions {
  // Rotors (0-based) off for the whole analysis: the report is that of the
  // remaining platform (robust1 then means: robust to one more failure).
  std::vector<int> failed;
  int failures = 1;                  // list every failure set of size 1..failures (0, 1 or 2)
  bool robust2 = false;              // evaluate robust2 even when failures < 2
  int tilt_samples = 360;            // points of the tilt curve over psi in [-pi, pi); 0: none
  int tilt_grid = kDefaultTiltGrid;  // azimuths sampled beside tilt_max's exact candidates
  bool certify = true;               // exact-LP hover inputs (hover_input, level_input)
  // Metric names to evaluate; empty: all. Parts no requested metric needs are skipped.
  std::vector<std::string> metrics;
};

struct Report {
  // Actuation
  int rank_F = 0, rank_M = 0, rank_W = 0;
  bool fully_actuated = false;
  // Force sets
  double force_volume = 0.0;      // vol F U [N^3]
  double moment_volume = 0.0;     // vol M U [N^3 m^3]
  double wrench_volume = 0.0;     // vol W U [N^6 m^3]
  double z0_volume = 0.0;         // [N^3]
  double z0_volume_thesis = 0.0;  // NaN when the thesis construction does not apply
  int z0_vertices = 0;
  // Hover
  double hover_force = 0.0;  // m g [N]
  bool level_hover = false;
  bool hoverable = false;
  double hover_margin = 0.0;  // [unit input]
  double max_force = 0.0;     // max |f| over Z0 [N]
  double hover_volume = 0.0;  // [N^3]
  double cap_volume = 0.0;    // [N^3]
  // Tilt [rad], NaN without level hover
  double tilt_max = 0.0, tilt_omni = 0.0;
  double tilt_max_azimuth = 0.0, tilt_omni_azimuth = 0.0;
  double roll_min = 0.0, roll_max = 0.0, pitch_min = 0.0, pitch_max = 0.0;
  VecX tilt_psi, tilt_delta;  // the curve delta_max(psi)
  // Design metrics (docs/model.md 14)
  double force_radius = 0.0;      // largest ball around f_h e3 inside Z0 [N]
  double moment_radius = 0.0;     // largest ball around 0 inside the level-hover moments [N m]
  double hover_effort = 0.0;      // min sum (c_f,i u_i)^2 / f_h^2 at level hover [1]
  double wrench_sigma_min = 0.0;  // smallest singular value of [F; M/l] [N per unit input]
  double wrench_condition = 0.0;  // its condition number [1]
  // Failures
  std::optional<bool> robust1, robust2;
  std::vector<FailureCase> failures;
  // Objects: only in a full report (no metrics listed in the options)
  Zonotope3 force_zonotope;
  Polytope z0, z0_thesis;
  Vec3 hover_direction = Vec3::UnitZ();  // body direction of the hover force at the margin
  VecX hover_input, level_input;         // exact-LP inputs (empty when not certified or infeasible)
};

// The accepted values of the numeric ReportOptions fields (option_limits.hpp).
const OptionLimits& report_option_limits();

// Throws std::invalid_argument for options outside report_option_limits() or an unknown metric.
void validate(const ReportOptions& options);

// Validates the platform and the options once, then analyses (docs/model.md sections 2-5).
Report analyze(const Platform& platform, const ReportOptions& options = {});

namespace detail {
// The stages (metrics.hpp) the options' metrics need; every stage for a full report.
unsigned report_stages(const ReportOptions& options);
// analyze() for a platform and options already validated, with their stages: the sweep
// engine's entry, which validates each point's platform once (when it is made).
Report analyze_validated(const Platform& platform, const ReportOptions& options, unsigned stages);
// The level-hover moments { M u : F u = f_h e3, u in U } of a normalized platform by
// enumeration of the slice's vertices and their hull: the fallback of the wrench-slice
// construction (docs/model.md 14) and its test oracle.
Polytope level_hover_moments_enumerated(const Normalized& platform);
}  // namespace detail

// The value of a metric as a double (flags 0/1, NaN when not evaluated); the metrics
// and their names are the registry of metrics.hpp.
double metric_value(const Report& report, const std::string& name);

}  // namespace gtmr
