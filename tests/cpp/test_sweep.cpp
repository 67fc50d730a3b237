#include <atomic>
#include <cmath>
#include <stdexcept>
#include <string>

#include <catch2/catch.hpp>

#include "gtmr/report.hpp"
#include "gtmr/sweep.hpp"

using namespace gtmr;

namespace {

constexpr double kDeg = M_PI / 180.0;

std::vector<double> degrees(double start, double stop, double step) {
  std::vector<double> v;
  for (double d = start; d <= stop + 1e-9; d += step) v.push_back(d * kDeg);
  return v;
}

SweepGrid hexa_grid(double step = 30.0) {
  SweepGrid g;
  g.base.n = 6;
  g.axes = {{"alpha", degrees(-90, 90, step)}, {"beta", degrees(-60, 60, step)}};
  return g;
}

bool same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

}  // namespace

TEST_CASE("a sweep equals point-by-point analyze() calls, bit for bit") {
  SweepGrid g = hexa_grid(30.0);
  g.axes.insert(g.axes.begin(), SweepAxis{"kappa", {0.0, 0.016}});
  SweepOptions o;
  o.threads = 3;
  const SweepResult r = sweep(g, o);
  REQUIRE(r.values.rows() == static_cast<Eigen::Index>(sweep_size(g)));
  REQUIRE(r.metrics.size() == metric_infos().size());
  CHECK_FALSE(r.cancelled);
  CHECK(r.evaluated == sweep_size(g));
  for (std::size_t i = 0; i < sweep_size(g); ++i) {
    const SweepPoint p = sweep_point(g, i);
    ReportOptions ro;
    ro.metrics = r.metrics;
    const Report rep = analyze(p.platform, ro);
    for (std::size_t j = 0; j < r.metrics.size(); ++j) {
      INFO("point " << i << " metric " << r.metrics[j]);
      CHECK(
          same(r.values(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)), metric_value(rep, r.metrics[j])));
    }
  }
}

TEST_CASE("a metric has the same bits whichever metrics are asked for, and in a full report") {
  SweepGrid g = hexa_grid(30.0);
  g.axes.insert(g.axes.begin(), SweepAxis{"kappa", {0.0, 0.016}});
  for (std::size_t i = 0; i < sweep_size(g); ++i) {
    const SweepPoint p = sweep_point(g, i);
    ReportOptions all;
    for (const MetricInfo& m : metric_infos()) all.metrics.push_back(m.name);
    ReportOptions table;
    table.failures = 2;  // robust2 from the failure table
    const Report every = analyze(p.platform, all), full = analyze(p.platform, table);
    CHECK(every.z0.dimension == -1);  // the objects only in a full report
    CHECK(full.z0.vertices.cols() == full.z0_vertices);
    for (const MetricInfo& m : metric_infos()) {
      INFO("point " << i << " metric " << m.name);
      ReportOptions one;
      one.metrics = {m.name};
      CHECK(same(m.value(analyze(p.platform, one)), m.value(every)));
      CHECK(same(m.value(full), m.value(every)));
    }
  }
}

TEST_CASE("grid order is row-major: the last axis varies fastest") {
  SweepGrid g;
  g.base.n = 6;
  g.axes = {{"rotors", {4, 6, 8}}, {"alpha", {0.1, 0.2}}, {"beta", {0.3, 0.4, 0.5, 0.6}}};
  CHECK(sweep_size(g) == 24);
  CHECK(sweep_shape(g) == std::vector<std::size_t>{3, 2, 4});
  // index = ((r * 2) + a) * 4 + b
  const SweepPoint p = sweep_point(g, (2 * 2 + 1) * 4 + 3);
  CHECK(p.platform.rotors.size() == 8);
  GtmrSpec s;
  s.n = 8;
  s.alpha = 0.2;
  s.beta = 0.6;
  const Platform q = make_gtmr(s);
  for (std::size_t i = 0; i < q.rotors.size(); ++i) CHECK((p.platform.rotors[i].axis - q.rotors[i].axis).norm() == 0.0);
}

TEST_CASE("thread count and index ranges do not change the numbers") {
  const SweepGrid g = hexa_grid(15.0);
  SweepOptions one;
  one.threads = 1;
  one.metrics = {"z0_volume", "tilt_omni", "hoverable", "robust1"};
  const SweepResult a = sweep(g, one);
  SweepOptions many = one;
  many.threads = 4;
  const SweepResult b = sweep(g, many);
  for (Eigen::Index i = 0; i < a.values.rows(); ++i)
    for (Eigen::Index j = 0; j < a.values.cols(); ++j) CHECK(same(a.values(i, j), b.values(i, j)));
  SweepOptions part = one;
  part.begin = 17;
  part.end = 40;
  const SweepResult c = sweep(g, part);
  REQUIRE(c.values.rows() == 23);
  for (Eigen::Index i = 0; i < c.values.rows(); ++i)
    for (Eigen::Index j = 0; j < c.values.cols(); ++j) CHECK(same(c.values(i, j), a.values(i + 17, j)));
}

TEST_CASE("failure-set and thrust-to-weight axes") {
  SweepGrid g;
  g.base.n = 6;
  g.base.alpha = 35 * kDeg;
  g.base.beta = 10 * kDeg;
  g.failure_sets = {{}, {0}, {2, 3}};
  g.axes = {{"thrust_to_weight", {2.0, 3.0}}, {"failed", {0, 1, 2}}};
  SweepOptions o;
  o.metrics = {"z0_volume", "hover_margin"};
  const SweepResult r = sweep(g, o);
  REQUIRE(r.values.rows() == 6);
  // docs/model.md section 9: the reference hexarotor, no failure.
  CHECK(r.values(0, 0) == Approx(5.516206).epsilon(1e-6));
  GtmrSpec s = g.base;
  s.thrust_to_weight = 3.0;
  ReportOptions ro;
  ro.metrics = o.metrics;
  ro.failed = {2, 3};
  const Report rep = analyze(make_gtmr(s), ro);
  CHECK(r.values(5, 0) == rep.z0_volume);
  CHECK(r.values(5, 1) == rep.hover_margin);
}

TEST_CASE("a fixed platform keeps its mass unless the thrust-to-weight ratio is swept") {
  GtmrSpec s;
  s.n = 6;
  s.alpha = 35 * kDeg;
  s.beta = 10 * kDeg;
  s.mass = 0.2;
  SweepGrid g;
  g.platform = make_gtmr(s);
  g.failure_sets = {{}, {1}};
  g.axes = {{"failed", {0, 1}}};
  CHECK(sweep_point(g, 0).platform.mass == 0.2);
  g.axes = {{"thrust_to_weight", {2.0}}};
  CHECK(sweep_point(g, 0).platform.mass == Approx(6.0 / (2.0 * 9.81)));
  g.axes = {{"alpha", {0.1}}};
  CHECK_THROWS_AS(validate(g), std::invalid_argument);
}

TEST_CASE("invalid grids are rejected with a message naming the value") {
  auto message = [](const SweepGrid& g) {
    try {
      validate(g);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  SweepGrid g = hexa_grid();
  g.axes.push_back({"gamma", {1.0}});
  CHECK_THAT(message(g), Catch::Contains("sweep axis 'gamma'") && Catch::Contains("alpha, beta"));
  g = hexa_grid();
  g.axes.push_back({"alpha", {1.0}});
  CHECK_THAT(message(g), Catch::Contains("given twice"));
  g = hexa_grid();
  g.axes[0].values.clear();
  CHECK_THAT(message(g), Catch::Contains("no values"));
  g = hexa_grid();
  g.axes[0].values[1] = std::nan("");
  CHECK_THAT(message(g), Catch::Contains("alpha"));
  g = hexa_grid();
  g.axes.push_back({"rotors", {4, 6.5}});
  CHECK_THAT(message(g), Catch::Contains("rotors = 6.5"));
  g = hexa_grid();
  g.axes.push_back({"arm_length", {-1.0}});
  CHECK_THAT(message(g), Catch::Contains("arm_length"));
  g = hexa_grid();
  g.base.mass = 1.0;
  g.axes.push_back({"thrust_to_weight", {2.0}});
  CHECK_THAT(message(g), Catch::Contains("fixed mass"));
  g = hexa_grid();
  g.axes.insert(g.axes.begin(), SweepAxis{"rotors", {4, 6}});
  g.failed = {4};
  CHECK_THAT(message(g), Catch::Contains("0..3"));
  g = hexa_grid();
  g.failure_sets = {{0}};
  g.axes.push_back({"failed", {1}});
  CHECK_THAT(message(g), Catch::Contains("failed = 1"));
  g = hexa_grid();
  SweepOptions o;
  o.metrics = {"volume"};
  CHECK_THROWS_WITH(sweep(g, o), Catch::Contains("metric 'volume'"));
  o.metrics = {};
  o.begin = 5;
  o.end = 4;
  CHECK_THROWS_AS(sweep(g, o), std::invalid_argument);
  CHECK_THROWS_AS(sweep_point(g, sweep_size(g)), std::invalid_argument);
}

TEST_CASE("progress is reported and cancellation stops the workers") {
  const SweepGrid g = hexa_grid(5.0);
  SweepOptions o;
  o.threads = 2;
  o.metrics = {"z0_volume", "tilt_max"};
  o.progress_interval = 1e-4;
  std::size_t calls = 0, last = 0;
  const SweepResult full = sweep(g, o, [&](std::size_t done, std::size_t total) {
    CHECK(total == sweep_size(g));
    CHECK(done >= last);
    last = done;
    ++calls;
    return true;
  });
  CHECK(calls >= 1);
  CHECK(last == sweep_size(g));  // the final call

  const SweepResult cancelled = sweep(g, o, [](std::size_t done, std::size_t) { return done < 10; });
  CHECK(cancelled.cancelled);
  CHECK(cancelled.evaluated < sweep_size(g));
  std::size_t marked = 0;
  for (std::size_t i = 0; i < cancelled.done.size(); ++i) {
    if (!cancelled.done[i]) continue;
    ++marked;
    CHECK(cancelled.values(static_cast<Eigen::Index>(i), 0) == full.values(static_cast<Eigen::Index>(i), 0));
  }
  CHECK(marked == cancelled.evaluated);

  CHECK_THROWS_WITH(sweep(g, o, [](std::size_t, std::size_t) -> bool { throw std::runtime_error("stop here"); }),
                    "stop here");

  std::atomic<bool> flag{true};
  o.cancel = &flag;
  const SweepResult none = sweep(g, o);
  CHECK(none.cancelled);
  CHECK(none.evaluated == 0);
}
