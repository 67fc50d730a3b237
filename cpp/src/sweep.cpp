#include "gtmr/sweep.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <limits>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include "detail/invalid_argument.hpp"
#include "detail/option_table.hpp"
#include "gtmr/interrupt.hpp"
#include "gtmr/report.hpp"

namespace gtmr {

namespace {

enum class Axis { alpha, beta, rotors, arm_length, kappa, thrust_to_weight, failed };

Axis axis_kind(const std::string& name) {
  const auto& names = sweep_axis_names();
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<Axis>(i);
  std::string known;
  for (const std::string& n : names) known += (known.empty() ? "" : ", ") + n;
  detail::invalid("sweep axis '" + name + "'", "one of " + known);
}

bool is_integer(double v) { return std::isfinite(v) && v == std::floor(v); }

std::string set_text(const std::vector<int>& s) {
  std::string t = "{";
  for (std::size_t i = 0; i < s.size(); ++i) t += (i ? ", " : "") + std::to_string(s[i]);
  return t + "}";
}

// Parameters of one point, decoded from the flat index.
struct PointParams {
  GtmrSpec spec;
  std::vector<int> failed;
};

PointParams point_params(const SweepGrid& g, std::size_t index) {
  PointParams p{g.base, g.failed};
  // Row-major decoding: the last axis varies fastest.
  for (std::size_t k = g.axes.size(); k-- > 0;) {
    const SweepAxis& a = g.axes[k];
    const std::size_t len = a.values.size();
    const double v = a.values[index % len];
    index /= len;
    switch (axis_kind(a.name)) {
      case Axis::alpha:
        p.spec.alpha = v;
        break;
      case Axis::beta:
        p.spec.beta = v;
        break;
      case Axis::rotors:
        p.spec.n = static_cast<int>(v);
        break;
      case Axis::arm_length:
        p.spec.arm_length = v;
        break;
      case Axis::kappa:
        p.spec.kappa = v;
        break;
      case Axis::thrust_to_weight:
        p.spec.thrust_to_weight = v;
        break;
      case Axis::failed:
        p.failed = g.failure_sets[static_cast<std::size_t>(v)];
        break;
    }
  }
  return p;
}

bool has_axis(const SweepGrid& g, const char* name) {
  for (const SweepAxis& a : g.axes)
    if (a.name == name) return true;
  return false;
}

// The platform of a point, validated once: a GTMR as make_gtmr() makes it, a fixed
// platform with the grid (validate(SweepGrid)) and, when its mass follows the swept
// thrust-to-weight ratio, that mass here.
Platform platform_of(const SweepGrid& g, const GtmrSpec& spec) {
  if (!g.platform) return make_gtmr(spec);
  Platform p = *g.platform;
  // A fixed platform keeps its mass unless the thrust-to-weight ratio is swept.
  if (has_axis(g, "thrust_to_weight")) {
    static const OptionLimit& mass = find_limit(platform_limits(), "mass");
    p.mass = max_total_thrust(p) / (spec.thrust_to_weight * p.g);
    check(mass, p.mass);
  }
  return p;
}

std::vector<std::string> metric_names(const std::vector<std::string>& requested) {
  if (!requested.empty()) {
    for (const std::string& m : requested) metric_info(m);  // throws for unknown names
    return requested;
  }
  std::vector<std::string> all;
  for (const MetricInfo& i : metric_infos()) all.push_back(i.name);
  return all;
}

}  // namespace

const std::vector<std::string>& sweep_axis_names() {
  static const std::vector<std::string> names = {"alpha", "beta", "rotors", "arm_length", "kappa", "thrust_to_weight",
                                                 "failed"};
  return names;
}

const OptionLimits& sweep_axis_limits() {
  using namespace detail;
  static const OptionLimits table = [] {
    const OptionLimit& rotors = analysis_rotor_limit();
    OptionLimit failed = integer_in("failed", 0, kNoBound, "", "index into failure_sets (below its length)");
    OptionLimits t;
    for (const std::string& name : sweep_axis_names()) {
      if (name == "rotors")
        t.push_back(rotors);
      else if (name == "failed")
        t.push_back(failed);
      else
        t.push_back(find_limit(gtmr_spec_limits(), name));
    }
    return t;
  }();
  return table;
}

const OptionLimits& sweep_option_limits() {
  using namespace detail;
  static const OptionLimits table = {
      integer_in("threads", 0, kNoBound, "", "worker threads; 0: all hardware threads"),
      find_limit(report_option_limits(), "tilt_grid"),
      positive("progress_interval", "s", "seconds between progress calls"),
  };
  return table;
}

void validate(const SweepGrid& g) {
  static const OptionLimit& rotors = find_limit(sweep_axis_limits(), "rotors");
  static const OptionLimit& thrust_to_weight = find_limit(sweep_axis_limits(), "thrust_to_weight");
  if (g.platform) {
    validate(*g.platform);
    check_analysis_rotors(static_cast<int>(g.platform->rotors.size()), "sweep platform");
  }
  std::set<std::string> seen;
  bool has_failed_axis = false;
  int min_n = g.platform ? static_cast<int>(g.platform->rotors.size()) : g.base.n;
  bool has_rotor_axis = false;
  for (const SweepAxis& a : g.axes) {
    const Axis kind = axis_kind(a.name);
    if (!seen.insert(a.name).second)
      detail::invalid("sweep axis '" + a.name + "' given twice", "each axis at most once");
    if (a.values.empty()) detail::invalid("sweep axis '" + a.name + "' has no values", "at least one value");
    if (g.platform && kind != Axis::thrust_to_weight && kind != Axis::failed)
      detail::invalid("sweep axis '" + a.name + "' with a fixed platform",
                      "only thrust_to_weight and failed axes (or a GTMR base)");
    if (kind == Axis::thrust_to_weight && !std::isnan(g.base.mass))
      detail::invalid("sweep axis 'thrust_to_weight' with a fixed mass " + detail::number_text(g.base.mass),
                      "base.mass = NaN (mass from TWR)");
    for (double v : a.values) {
      switch (kind) {
        case Axis::rotors:
          check(rotors, v);
          if (!has_rotor_axis || v < min_n) min_n = static_cast<int>(v);
          has_rotor_axis = true;
          break;
        case Axis::failed:
          if (!is_integer(v) || v < 0 || v >= static_cast<double>(g.failure_sets.size()))
            detail::invalid("failed = " + detail::number_text(v),
                            "an index into failure_sets, 0.." + std::to_string(int(g.failure_sets.size()) - 1));
          break;
        case Axis::thrust_to_weight:
          check(thrust_to_weight, v);
          break;
        default:  // alpha, beta finite; arm, kappa >= 0 (the GTMR generator's table)
          check(find_limit(sweep_axis_limits(), a.name), v);
      }
    }
    if (kind == Axis::alpha || kind == Axis::beta || kind == Axis::arm_length || kind == Axis::kappa) {
      // The generator also refuses lengths and drags outside the scales it can represent
      // (docs/model.md section 8.2), which are monotone in the value: its two extremes
      // decide for the whole axis, so that validating costs O(values), not a GTMR each.
      const auto [lo, hi] = std::minmax_element(a.values.begin(), a.values.end());
      for (double v : {*lo, *hi}) {
        GtmrSpec spec = g.base;
        spec.n = std::max(1, spec.n);
        if (kind == Axis::alpha) spec.alpha = v;
        if (kind == Axis::beta) spec.beta = v;
        if (kind == Axis::arm_length) spec.arm_length = v;
        if (kind == Axis::kappa) spec.kappa = v;
        make_gtmr(spec);
      }
    }
    has_failed_axis = has_failed_axis || kind == Axis::failed;
  }
  if (!g.platform) {  // the fixed fields themselves
    if (!has_rotor_axis) check(rotors, g.base.n, "n");
    GtmrSpec base = g.base;
    if (has_rotor_axis) base.n = min_n;
    make_gtmr(base);
  }
  if (has_failed_axis && !g.failed.empty())
    detail::invalid("a fixed failure set " + set_text(g.failed) + " and a 'failed' axis", "one of them");
  std::vector<std::vector<int>> sets = g.failure_sets;
  sets.push_back(g.failed);
  for (const auto& s : sets) {
    std::set<int> uniq(s.begin(), s.end());
    if (uniq.size() != s.size())
      detail::invalid("failure set " + set_text(s) + " repeats a rotor", "distinct rotor indices");
    for (int i : s)
      if (i < 0 || i >= min_n)
        detail::invalid("failure set " + set_text(s), "0-based rotor indices in 0.." + std::to_string(min_n - 1) +
                                                          " (the smallest rotor count of the grid is " +
                                                          std::to_string(min_n) + ")");
    if (static_cast<int>(s.size()) >= min_n)
      detail::invalid("failure set " + set_text(s) + " turns every rotor off", "at least one working rotor");
  }
  // The grid size must fit in size_t.
  std::size_t size = 1;
  for (const SweepAxis& a : g.axes) {
    if (size > std::numeric_limits<std::size_t>::max() / a.values.size())
      detail::invalid("sweep grid size", "fewer points");
    size *= a.values.size();
  }
}

std::vector<std::size_t> sweep_shape(const SweepGrid& g) {
  std::vector<std::size_t> shape;
  for (const SweepAxis& a : g.axes) shape.push_back(a.values.size());
  return shape;
}

std::size_t sweep_size(const SweepGrid& g) {
  std::size_t size = 1;
  for (const SweepAxis& a : g.axes) size *= a.values.size();
  return size;
}

SweepPoint sweep_point(const SweepGrid& g, std::size_t index) {
  const std::size_t size = sweep_size(g);
  if (index >= size) detail::invalid("sweep point index " + std::to_string(index), "0.." + std::to_string(size - 1));
  PointParams p = point_params(g, index);
  return {platform_of(g, p.spec), p.failed};
}

SweepResult sweep(const SweepGrid& g, const SweepOptions& o, const SweepProgress& progress) {
  validate(g);
  static const OptionLimits& t = sweep_option_limits();
  check(find_limit(t, "threads"), o.threads);
  check(find_limit(t, "tilt_grid"), o.tilt_grid);
  check(find_limit(t, "progress_interval"), o.progress_interval);
  const std::size_t size = sweep_size(g);
  const std::size_t end = std::min(o.end, size);
  if (o.begin > end)
    detail::invalid("sweep range [" + std::to_string(o.begin) + ", " + std::to_string(o.end) + ")",
                    "0 <= begin <= end <= " + std::to_string(size));

  SweepResult res;
  res.metrics = metric_names(o.metrics);
  res.begin = o.begin;
  res.end = end;
  const std::size_t count = end - o.begin;
  const auto n_metrics = static_cast<Eigen::Index>(res.metrics.size());
  res.values =
      RowMatrix::Constant(static_cast<Eigen::Index>(count), n_metrics, std::numeric_limits<double>::quiet_NaN());
  res.done.assign(count, 0);

  std::vector<const MetricInfo*> infos;  // looked up once, not per point
  for (const std::string& m : res.metrics) infos.push_back(&metric_info(m));
  ReportOptions ro;
  ro.metrics = res.metrics;  // explicit: no failure table, tilt curve or LP certificates
  ro.failures = 0;
  ro.tilt_samples = 0;
  ro.certify = false;
  ro.tilt_grid = o.tilt_grid;
  validate(ro);  // once; every point then runs analyze() without validating again
  const unsigned stages = detail::report_stages(ro);

  unsigned hw = std::thread::hardware_concurrency();
  std::size_t threads = o.threads > 0 ? static_cast<std::size_t>(o.threads) : (hw > 0 ? hw : 1);
  threads = std::max<std::size_t>(1, std::min(threads, count));

  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<bool> stop{false};
  std::mutex mutex;
  std::condition_variable finished_cv;
  std::size_t finished = 0;
  std::exception_ptr error;

  auto stopped = [&] { return stop.load(std::memory_order_relaxed) || (o.cancel && o.cancel->load()); };
  auto worker = [&] {
    ReportOptions local = ro;
    // A stop reaches the point in progress: poll_interrupt() throws Interrupted, and the
    // point is left out (whoever stopped knows why).
    const InterruptScope stop_scope(&stop);
    const InterruptScope cancel_scope(o.cancel);
    try {
      while (!stopped()) {
        const std::size_t row = next.fetch_add(1);
        if (row >= count) break;
        const std::size_t index = o.begin + row;
        try {
          const PointParams pp = point_params(g, index);
          local.failed = pp.failed;
          const Report r = detail::analyze_validated(platform_of(g, pp.spec), local, stages);
          for (Eigen::Index j = 0; j < n_metrics; ++j)
            res.values(static_cast<Eigen::Index>(row), j) = infos[static_cast<std::size_t>(j)]->value(r);
        } catch (const Interrupted&) {
          break;
        } catch (const std::invalid_argument& e) {  // bad input stays bad input (ValueError)
          throw std::invalid_argument("sweep point " + std::to_string(index) + ": " + e.what());
        } catch (const std::exception& e) {
          throw std::runtime_error("sweep point " + std::to_string(index) + ": " + e.what());
        }
        res.done[row] = 1;
        done.fetch_add(1);
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex);
      if (!error) error = std::current_exception();
      stop = true;
    }
    std::lock_guard<std::mutex> lock(mutex);
    ++finished;
    finished_cv.notify_all();
  };

  std::vector<std::thread> pool;
  pool.reserve(threads);
  if (count > 0) {
    for (std::size_t t = 0; t < threads; ++t) pool.emplace_back(worker);
  }
  std::exception_ptr progress_error;
  const auto interval = std::chrono::duration<double>(o.progress_interval);
  {
    std::unique_lock<std::mutex> lock(mutex);
    while (finished < pool.size()) {
      finished_cv.wait_for(lock, interval, [&] { return finished == pool.size(); });
      if (finished == pool.size() || !progress || stop) continue;
      lock.unlock();
      bool keep_going = true;
      try {
        keep_going = progress(done.load(), count);
      } catch (...) {
        progress_error = std::current_exception();
        keep_going = false;
      }
      if (!keep_going) stop = true;
      lock.lock();
    }
  }
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  if (progress_error) std::rethrow_exception(progress_error);
  res.evaluated = done.load();
  res.cancelled = res.evaluated < count;
  if (progress && !res.cancelled) {
    progress(res.evaluated, count);
  }
  return res;
}

}  // namespace gtmr
