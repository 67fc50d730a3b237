// Design-space sweeps (sweep.hpp): the grid, one point, and the threaded engine
// with the GIL released, progress polled on the calling thread and Ctrl-C
// (KeyboardInterrupt) cancelling the workers cleanly.
#include <cmath>
#include <limits>

#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "gtmr/sweep.hpp"
#include "long_call.hpp"

namespace py = pybind11;
using namespace gtmr;

namespace gtmr_bindings {

namespace {

std::vector<SweepAxis> to_axes(const py::object& obj) {
  std::vector<SweepAxis> axes;
  py::object items = py::isinstance<py::dict>(obj) ? py::object(obj.attr("items")()) : obj;
  for (py::handle item : items) {
    py::sequence pair = py::reinterpret_borrow<py::sequence>(item);
    if (!py::isinstance<py::sequence>(item) || py::isinstance<py::str>(item) || py::len(pair) != 2)
      throw py::value_error("axes: expected (name, values) pairs or a dict name -> values");
    if (!py::isinstance<py::str>(pair[0])) throw py::value_error("axes: axis names must be strings");
    SweepAxis a;
    a.name = pair[0].cast<std::string>();
    const VecX v = to_vector(pair[1], -1, "axis '" + a.name + "' values");
    a.values.assign(v.data(), v.data() + v.size());
    axes.push_back(std::move(a));
  }
  return axes;
}

std::vector<std::vector<int>> to_sets(const py::object& obj) {
  std::vector<std::vector<int>> sets;
  if (obj.is_none()) return sets;
  for (py::handle s : obj) {
    std::vector<int> set;
    for (py::handle i : s) {
      if (!py::isinstance<py::int_>(i)) throw py::value_error("failure_sets: expected lists of 0-based rotor indices");
      set.push_back(i.cast<int>());
    }
    sets.push_back(std::move(set));
  }
  return sets;
}

std::vector<int> to_ints(const py::object& obj, const char* name) {
  std::vector<int> out;
  if (obj.is_none()) return out;
  for (py::handle i : obj) {
    if (!py::isinstance<py::int_>(i)) throw py::value_error(std::string(name) + ": expected 0-based rotor indices");
    out.push_back(i.cast<int>());
  }
  return out;
}

// The grid as plain Python values (the state of its pickle and what files record):
// axes as [(name, [values])], the GTMR base, the platform's state or None, the sets.
py::dict grid_state(const SweepGrid& g) {
  py::list axes;
  for (const SweepAxis& a : g.axes) axes.append(py::make_tuple(a.name, a.values));
  py::dict base;
  const GtmrSpec& s = g.base;
  base["n"] = s.n;
  base["alpha"] = s.alpha;
  base["beta"] = s.beta;
  base["arm_length"] = s.arm_length;
  base["c_f"] = s.c_f;
  base["kappa"] = s.kappa;
  base["u_max"] = s.u_max;
  base["mass"] = std::isnan(s.mass) ? py::object(py::none()) : py::object(py::float_(s.mass));
  base["thrust_to_weight"] = s.thrust_to_weight;
  base["inertia"] = s.inertia;
  base["g"] = s.g;
  py::dict d;
  d["axes"] = axes;
  d["base"] = base;
  d["platform"] = g.platform ? py::object(platform_state(*g.platform)) : py::object(py::none());
  d["failure_sets"] = g.failure_sets;
  d["failed"] = g.failed;
  return d;
}

SweepGrid grid_from_state(const py::dict& d) {
  for (const char* key : {"axes", "base", "platform", "failure_sets", "failed"})
    if (!d.contains(key)) throw py::value_error(std::string("SweepGrid state: missing '") + key + "'");
  const py::dict base = d["base"];
  SweepGrid g;
  g.axes = to_axes(d["axes"]);
  g.base = to_gtmr_spec(base["n"].cast<int>(), base["alpha"].cast<double>(), base["beta"].cast<double>(),
                        base["arm_length"].cast<double>(), base["c_f"].cast<double>(), base["kappa"].cast<double>(),
                        base["u_max"].cast<double>(), base["mass"], base["thrust_to_weight"].cast<double>(),
                        base["inertia"], base["g"].cast<double>());
  if (!d["platform"].is_none()) g.platform = platform_from_state(d["platform"]);
  g.failure_sets = to_sets(d["failure_sets"]);
  g.failed = to_ints(d["failed"], "failed");
  validate(g);
  return g;
}

py::list axes_list(const SweepGrid& g) {
  py::list out;
  for (const SweepAxis& a : g.axes) {
    Eigen::Map<const VecX> v(a.values.data(), static_cast<Eigen::Index>(a.values.size()));
    out.append(py::make_tuple(a.name, VecX(v)));
  }
  return out;
}

}  // namespace

void bind_sweep(py::module_& m) {
  m.attr("SWEEP_AXES") = py::tuple(py::cast(sweep_axis_names()));

  py::class_<SweepGrid>(m, "SweepGrid", R"doc(A Cartesian grid of GTMR parameters and failure sets (sweep.hpp).

axes          : (name, values) pairs or a dict, first axis outermost, last fastest.
                Names: alpha, beta [rad], rotors, arm_length [m], kappa [N m],
                thrust_to_weight, failed (indices into failure_sets).
n, alpha, beta, arm_length, c_f, kappa, u_max, mass, thrust_to_weight, inertia, g:
                the fixed GTMR parameters (as make_gtmr); an axis overrides its field.
platform      : a fixed Platform instead of the GTMR (axes thrust_to_weight, failed only).
failure_sets  : lists of 0-based rotors the 'failed' axis selects from ([] = none).
failed        : rotors (0-based) off at every point when there is no 'failed' axis.)doc")
      .def(py::init([](const SweepAxes& axes, int n, double alpha, double beta, double arm_length, double c_f,
                       double kappa, double u_max, const OptionalFloat& mass, double thrust_to_weight,
                       const OptionalArrayLike& inertia, double g, const OptionalPlatform& platform,
                       const OptionalFailureSets& failure_sets, const OptionalRotorIndices& failed) {
             SweepGrid grid;
             grid.axes = to_axes(axes);
             grid.base =
                 to_gtmr_spec(n, alpha, beta, arm_length, c_f, kappa, u_max, mass, thrust_to_weight, inertia, g);
             if (!platform.is_none()) grid.platform = platform.cast<Platform>();
             grid.failure_sets = to_sets(failure_sets);
             grid.failed = to_ints(failed, "failed");
             validate(grid);
             return grid;
           }),
           py::arg("axes"), py::kw_only(), py::arg("n") = GtmrSpec{}.n, py::arg("alpha") = GtmrSpec{}.alpha,
           py::arg("beta") = GtmrSpec{}.beta, py::arg("arm_length") = GtmrSpec{}.arm_length,
           py::arg("c_f") = GtmrSpec{}.c_f, py::arg("kappa") = GtmrSpec{}.kappa, py::arg("u_max") = GtmrSpec{}.u_max,
           py::arg("mass") = py::none(), py::arg("thrust_to_weight") = GtmrSpec{}.thrust_to_weight,
           py::arg("inertia") = py::none(), py::arg("g") = GtmrSpec{}.g, py::arg("platform") = py::none(),
           py::arg("failure_sets") = py::none(), py::arg("failed") = py::none())
      .def_static(
          "limits", [] { return limits_dict(sweep_axis_limits()); },
          "The accepted values of every axis (name -> OptionLimit); the fixed parameters are "
          "gtmr_spec_limits().")
      .def(py::pickle(&grid_state, [](const py::dict& d) { return grid_from_state(d); }))
      .def("to_dict", &grid_state, "The grid as plain Python values (axes, base, platform state, failure sets).")
      .def_static("from_dict", &grid_from_state, py::arg("state"), "The grid of a to_dict() result (validated).")
      .def_property_readonly("axes", &axes_list, "[(name, values)] in grid order.")
      .def_property_readonly(
          "axis_names",
          [](const SweepGrid& g) {
            std::vector<std::string> names;
            for (const SweepAxis& a : g.axes) names.push_back(a.name);
            return names;
          },
          "Axis names in grid order.")
      .def_property_readonly(
          "shape",
          [](const SweepGrid& g) {
            py::list shape;
            for (std::size_t s : sweep_shape(g)) shape.append(s);
            return py::tuple(shape);
          },
          "Length of every axis.")
      .def_property_readonly("size", &sweep_size, "Number of points.")
      .def_readonly("failure_sets", &SweepGrid::failure_sets, "Rotor sets (0-based) the 'failed' axis selects from.")
      .def_readonly("failed", &SweepGrid::failed, "Rotors (0-based) off at every point (no 'failed' axis).")
      .def(
          "point",
          [](const SweepGrid& g, std::size_t index) {
            SweepPoint p = sweep_point(g, index);
            return py::make_tuple(p.platform, p.failed);
          },
          py::arg("index"), "(Platform, failed rotors) at flat row-major index `index`.");

  m.def(
      "sweep",
      [](const SweepGrid& grid, const MetricNames& metrics, std::size_t begin, const OptionalIndex& end, int threads,
         int tilt_grid, const SweepProgressCallback& progress, double progress_interval) {
        SweepOptions o;
        if (!metrics.is_none()) {
          if (py::isinstance<py::str>(metrics)) {
            o.metrics = {metrics.cast<std::string>()};
          } else {
            for (py::handle h : metrics) {
              if (!py::isinstance<py::str>(h)) throw py::value_error("metrics: expected metric names (strings)");
              o.metrics.push_back(h.cast<std::string>());
            }
          }
        }
        o.begin = begin;
        if (!end.is_none()) o.end = end.cast<std::size_t>();
        o.threads = threads;
        o.tilt_grid = tilt_grid;
        o.progress_interval = progress_interval;
        // Runs on the calling thread with the GIL released by the caller: take it back
        // to look for Ctrl-C and to call the user's callback; either may raise, which
        // makes the engine stop its workers and rethrow.
        const SweepProgress poll = [&progress](std::size_t done, std::size_t total) {
          py::gil_scoped_acquire gil;
          check_python_signals();
          if (!progress.is_none()) progress(done, total);
          return true;
        };
        SweepResult r;
        {
          py::gil_scoped_release release;
          r = sweep(grid, o, poll);
        }
        return r.values;
      },
      py::arg("grid"), py::arg("metrics") = py::none(), py::arg("begin") = 0, py::arg("end") = py::none(),
      py::arg("threads") = 0, py::arg("tilt_grid") = ReportOptions{}.tilt_grid, py::arg("progress") = py::none(),
      py::arg("progress_interval") = SweepOptions{}.progress_interval,
      R"doc(Evaluate metrics at the points [begin, end) of a SweepGrid on `threads` C++ threads.

Returns an array (end - begin, len(metrics)) in metric_value() units (SI,
radians, flags 0/1, NaN where undefined), identical to point-by-point analyze()
calls. metrics: names (default: all, in METRICS order). progress(done, total)
is called on this thread every progress_interval seconds and at the end; an
exception from it (or KeyboardInterrupt) stops the workers and propagates.)doc");
}

}  // namespace gtmr_bindings
