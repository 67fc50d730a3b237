// Design-space sweeps: Report metrics (docs/model.md section 10) evaluated over a
// Cartesian grid of GTMR parameters and rotor-failure sets, on all cores.
//
// Every point is one call of `analyze` with `ReportOptions::metrics`, so a
// sweep computes exactly what a point-by-point loop would, bit for bit, for
// any thread count and any split of the grid into index ranges (chunks).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "gtmr/platform.hpp"
#include "gtmr/report.hpp"
#include "gtmr/types.hpp"

namespace gtmr {

// One axis of a sweep grid. Names and units of the values:
//   "alpha", "beta"     [rad]   GTMR tilt angles
//   "rotors"            [1]     rotor count n (integer values >= 1)
//   "arm_length"        [m]
//   "kappa"             [N m per unit input]
//   "thrust_to_weight"  [1]     f_h = sum c_f u_max / TWR (base without a fixed mass)
//   "failed"            [1]     index into SweepGrid::failure_sets
struct SweepAxis {
  std::string name;
  std::vector<double> values;
};

// The axis names above, in the order listed.
const std::vector<std::string>& sweep_axis_names();
// The accepted values of every axis, in the same order (option_limits.hpp): rotors
// analysis_rotor_limit() (platform.hpp), failed an index into failure_sets, the others as
// gtmr_spec_limits().
const OptionLimits& sweep_axis_limits();

struct SweepGrid {
  // Fixed parameters of the GTMR; an axis overrides its field at every point.
  GtmrSpec base;
  // A fixed platform instead of the GTMR generator: only the axes
  // "thrust_to_weight" and "failed" apply then.
  std::optional<Platform> platform;
  // The grid is their Cartesian product: first axis outermost, last fastest
  // (row-major, like numpy's C order).
  std::vector<SweepAxis> axes;
  // The rotor sets (0-based) a "failed" axis selects from; {} is "no failure".
  std::vector<std::vector<int>> failure_sets;
  // Rotors (0-based) off at every point when there is no "failed" axis.
  std::vector<int> failed;
};

// Throws std::invalid_argument naming the first invalid axis, value or field
// and the accepted range (unknown or repeated axis, empty axis, values a GTMR
// or analyze() would reject, failure sets out of range for the smallest n).
void validate(const SweepGrid& grid);

// Length of every axis, and their product (the number of points).
std::vector<std::size_t> sweep_shape(const SweepGrid& grid);
std::size_t sweep_size(const SweepGrid& grid);

// The platform and failure set at flat (row-major) index `index` of a grid
// validate() accepts; throws std::invalid_argument for an index out of range.
struct SweepPoint {
  Platform platform;
  std::vector<int> failed;
};
SweepPoint sweep_point(const SweepGrid& grid, std::size_t index);

struct SweepOptions {
  std::vector<std::string> metrics;                // metric names to evaluate; empty: all of them
  std::size_t begin = 0;                           // evaluate the flat index range [begin, end)
  std::size_t end = static_cast<std::size_t>(-1);  // clipped to the grid size
  int threads = 0;                                 // worker threads; 0: std::thread::hardware_concurrency()
  int tilt_grid = ReportOptions{}.tilt_grid;       // as analyze() by default
  double progress_interval = 0.1;                  // seconds between progress calls, > 0
  // Optional external cancellation (set from any thread); reaches a worker within a point
  // too (interrupt.hpp), which is then left out (done = 0).
  const std::atomic<bool>* cancel = nullptr;
};

// The accepted values of the numeric SweepOptions fields.
const OptionLimits& sweep_option_limits();

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

struct SweepResult {
  std::vector<std::string> metrics;  // column names
  std::size_t begin = 0, end = 0;    // the range evaluated
  // One row per point of [begin, end), one column per metric, as metric_value()
  // gives them: SI units and radians, flags 0/1, NaN where undefined.
  RowMatrix values;
  std::vector<std::uint8_t> done;  // per row: 1 when evaluated (all, unless cancelled)
  std::size_t evaluated = 0;
  bool cancelled = false;
};

// Progress, called on the calling thread every progress_interval seconds and
// once at the end (done == total when complete). Return false to cancel; an
// exception thrown by it also cancels and is rethrown once the workers stopped.
using SweepProgress = std::function<bool(std::size_t done, std::size_t total)>;

// Evaluates the metrics at every point of [begin, end) on `threads` worker
// threads (dynamic scheduling, one point at a time, since the cost of a point
// varies across the design space). The calling thread only reports progress.
// No worker outlives the call; an exception at a point is rethrown naming it. A stop (an
// error, a progress callback's false or exception, `cancel`) interrupts the points in
// progress (interrupt.hpp): the workers stop within about a millisecond of work.
SweepResult sweep(const SweepGrid& grid, const SweepOptions& options = {}, const SweepProgress& progress = {});

}  // namespace gtmr
