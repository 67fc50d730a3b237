// Hover, tilt, failures and the Report.
#include <cmath>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "gtmr/failure.hpp"
#include "gtmr/hover.hpp"
#include "gtmr/report.hpp"
#include "long_call.hpp"

namespace py = pybind11;
using namespace gtmr;

namespace gtmr_bindings {

namespace {

py::dict failure_dict(const FailureCase& c) {
  py::dict d;
  d["failed"] = c.failed;
  d["rank_F"] = c.rank_F;
  d["rank_M"] = c.rank_M;
  d["rank_W"] = c.rank_W;
  d["level_hover"] = c.level_hover;
  d["hoverable"] = c.hoverable;
  d["hover_margin"] = c.hover_margin;
  d["max_force"] = c.max_force;
  d["z0_volume"] = c.z0_volume;
  d["tilt_max"] = c.tilt_max;
  d["tilt_omni"] = c.tilt_omni;
  return d;
}

// A metric as the Python value its kind calls for: flags bool (None when not evaluated),
// counts int, reals and angles float.
py::object metric_py(const Report& r, const MetricInfo& m) {
  const double v = m.value(r);
  if (m.kind == MetricKind::flag) {
    if (std::isnan(v)) return py::none();
    return py::bool_(v != 0.0);
  }
  if (m.kind == MetricKind::count) return py::int_(static_cast<long>(v));
  return py::float_(v);
}

std::vector<std::string> to_names(const py::object& obj) {
  std::vector<std::string> out;
  if (obj.is_none()) return out;
  if (py::isinstance<py::str>(obj)) return {obj.cast<std::string>()};
  for (py::handle h : obj) {
    if (!py::isinstance<py::str>(h)) throw py::value_error("metrics: expected metric names (strings)");
    out.push_back(h.cast<std::string>());
  }
  return out;
}

}  // namespace

void bind_analysis(py::module_& m) {
  m.def("hover_force", &hover_force, py::arg("platform"), "f_h = m g [N].");
  m.def("level_hover", &level_hover, py::arg("z0"), py::arg("hover_force"), "Whether f_h e3 lies in Z0.");

  py::class_<StaticHover>(m, "StaticHover", "Static hoverability and its margin (docs/model.md section 4).")
      .def_readonly("hoverable", &StaticHover::hoverable)
      .def_readonly("rank_M", &StaticHover::rank_M, "rank of M over the working rotors")
      .def_readonly("margin", &StaticHover::margin,
                    "largest t with some u, t <= u_i <= u_max - t, M u = 0, |F u| = f_h [unit input]; -inf when no "
                    "widening of the bounds gives one (docs/model.md 4.2)")
      .def_readonly("direction", &StaticHover::direction, "body direction of the hover force at the margin")
      .def_readonly("input", &StaticHover::input,
                    "an input at the margin with F u = f_h direction (the exact LP's when certified)")
      .def_readonly("lp_margin", &StaticHover::lp_margin,
                    "the exact LP's optimum at `direction` (certify=True; NaN if it failed)")
      .def_readonly("certified", &StaticHover::certified,
                    "lp_margin equals margin within 1e-9 max u_max (certify=True)");
  m.def(
      "static_hover",
      [](const Platform& p, const OptionalRotorIndices& failed, bool certify) {
        const auto f = to_indices(failed, static_cast<int>(p.rotors.size()), "failed");
        const LongCall call;
        return static_hover(p, f, certify);
      },
      py::arg("platform"), py::arg("failed") = py::none(), py::arg("certify") = false,
      "Static hoverability, exact margin and (certify=True) an LP-certified hover input.");
  m.def(
      "hover_lp",
      [](const Platform& p, const OptionalRotorIndices& failed, const ArrayLike& force) -> HoverLpResult {
        const auto f = to_indices(failed, static_cast<int>(p.rotors.size()), "failed");
        double t = 0.0;
        VecX u;
        const bool ok = hover_lp(p, f, to_vector(force, 3, "force"), t, u);
        if (!ok) return HoverLpResult(py::make_tuple(py::none(), py::none()));
        return HoverLpResult(py::make_tuple(t, u));
      },
      py::arg("platform"), py::arg("failed"), py::arg("force"),
      "Exact LP: max t s.t. M u = 0, F u = force, t <= u_i <= u_max,i - t. Returns (t, u) or (None, None).");
  m.def("hover_volume", &hover_volume, py::arg("z0"), py::arg("hover_force"), "vol(Z0 with f_z >= f_h) [N^3].");
  m.def("cap_volume", &cap_volume, py::arg("z0"), py::arg("hover_force"), "vol(Z0 outside Ball(f_h)) [N^3].");
  m.def("tilt_limit", &tilt_limit, py::arg("z0"), py::arg("hover_force"), py::arg("psi"),
        "delta_max(psi) [rad]; NaN without level hover, pi when the whole meridian is feasible.");
  m.def(
      "tilt_curve",
      [](const Polytope& z0, double fh, const ArrayLike& psi) { return tilt_curve(z0, fh, to_vector(psi, -1, "psi")); },
      py::arg("z0"), py::arg("hover_force"), py::arg("psi"), "delta_max at every azimuth of `psi` [rad].");
  py::class_<TiltLimits>(m, "TiltLimits", "Extremes of the tilt curve and roll/pitch ranges [rad].")
      .def_readonly("tilt_max", &TiltLimits::tilt_max)
      .def_readonly("tilt_max_azimuth", &TiltLimits::tilt_max_azimuth)
      .def_readonly("tilt_omni", &TiltLimits::tilt_omni)
      .def_readonly("tilt_omni_azimuth", &TiltLimits::tilt_omni_azimuth)
      .def_readonly("roll_min", &TiltLimits::roll_min)
      .def_readonly("roll_max", &TiltLimits::roll_max)
      .def_readonly("pitch_min", &TiltLimits::pitch_min)
      .def_readonly("pitch_max", &TiltLimits::pitch_max);
  m.def("tilt_limits", &tilt_limits, py::arg("z0"), py::arg("hover_force"), py::arg("grid") = ReportOptions{}.tilt_grid,
        "tilt_max (exact candidates, a grid of `grid` azimuths as a safety net), tilt_omni (closed form), roll and "
        "pitch ranges.");

  py::class_<FailureCase>(m, "FailureCase", "Analysis with the rotors in `failed` (0-based) off.")
      .def_readonly("failed", &FailureCase::failed)
      .def_readonly("rank_F", &FailureCase::rank_F)
      .def_readonly("rank_M", &FailureCase::rank_M)
      .def_readonly("rank_W", &FailureCase::rank_W)
      .def_readonly("level_hover", &FailureCase::level_hover)
      .def_readonly("hoverable", &FailureCase::hoverable)
      .def_readonly("hover_margin", &FailureCase::hover_margin)
      .def_readonly("max_force", &FailureCase::max_force)
      .def_readonly("z0_volume", &FailureCase::z0_volume)
      .def_readonly("tilt_max", &FailureCase::tilt_max)
      .def_readonly("tilt_omni", &FailureCase::tilt_omni)
      .def("to_dict", &failure_dict);
  m.def("failure_sets", &failure_sets, py::arg("n"), py::arg("k"), "All k-subsets of range(n).");
  m.def(
      "analyze_failure",
      [](const Platform& p, const RotorIndices& failed, int grid) {
        const auto f = to_indices(failed, static_cast<int>(p.rotors.size()), "failed");
        const LongCall call;
        return analyze_failure(p, f, grid);
      },
      py::arg("platform"), py::arg("failed"), py::arg("tilt_grid") = ReportOptions{}.tilt_grid,
      "Ranks, hoverability and margin, Z0 and tilt limits with the rotors in `failed` (0-based) off.");
  m.def(
      "robust_to_failures",
      [](const Platform& p, int k) {
        const LongCall call;
        return robust_to_failures(p, k);
      },
      py::arg("platform"), py::arg("k"), "Statically hoverable after every failure set of size k.");

  py::class_<MetricInfo>(m, "MetricInfo",
                         "A metric of the registry (metrics.hpp, docs/model.md section 10): name, SI unit, kind, "
                         "description and the analysis stages it needs.")
      .def_readonly("name", &MetricInfo::name)
      .def_readonly("unit", &MetricInfo::unit, "SI unit; 'rad' for angles, '1' for counts and flags")
      .def_property_readonly(
          "kind", [](const MetricInfo& i) { return std::string(metric_kind_name(i.kind)); },
          "'count', 'flag', 'real' or 'angle'")
      .def_readonly("description", &MetricInfo::description)
      .def_property_readonly(
          "stages", [](const MetricInfo& i) { return stage_names(i.stages); },
          "the parts of analyze() the metric needs")
      .def_property_readonly("is_angle", &MetricInfo::is_angle, "kind == 'angle'")
      .def("__repr__", [](const MetricInfo& i) { return "MetricInfo(" + i.name + " [" + i.unit + "])"; });
  m.def("metric_infos", &metric_infos, "The metrics of the registry (docs/model.md section 10), in order.");
  m.def("metric_info", &metric_info, py::arg("name"),
        "The MetricInfo of a metric name; ValueError lists the known names.");
  {
    py::list names;
    for (const MetricInfo& i : metric_infos()) names.append(i.name);
    m.attr("METRICS") = py::tuple(names);
  }

  auto report = py::class_<Report>(m, "Report", "Every metric of docs/model.md section 10 (SI units, radians).");
  for (const MetricInfo& info : metric_infos()) {
    const MetricInfo i = info;
    const std::string doc = i.description + " [" + i.unit + "]";
    // One getter per kind, so that the signature names the Python type of the value.
    if (i.kind == MetricKind::flag)
      report.def_property_readonly(
          i.name.c_str(), [i](const Report& r) { return OptionalFlag(metric_py(r, i)); }, doc.c_str());
    else if (i.kind == MetricKind::count)
      report.def_property_readonly(
          i.name.c_str(), [i](const Report& r) { return py::int_(metric_py(r, i)); }, doc.c_str());
    else
      report.def_property_readonly(
          i.name.c_str(), [i](const Report& r) { return py::float_(metric_py(r, i)); }, doc.c_str());
  }
  report.def_readonly("hover_force", &Report::hover_force, "m g [N]")
      .def_readonly("tilt_max_azimuth", &Report::tilt_max_azimuth, "[rad]")
      .def_readonly("tilt_omni_azimuth", &Report::tilt_omni_azimuth, "[rad]")
      .def_readonly("tilt_psi", &Report::tilt_psi, "azimuths of the tilt curve [rad]")
      .def_readonly("tilt_delta", &Report::tilt_delta, "delta_max at tilt_psi [rad]")
      .def_readonly("failures", &Report::failures)
      .def_readonly("force_zonotope", &Report::force_zonotope)
      .def_readonly("z0", &Report::z0)
      .def_readonly("z0_thesis", &Report::z0_thesis)
      .def_readonly("hover_direction", &Report::hover_direction)
      .def_readonly("hover_input", &Report::hover_input)
      .def_readonly("level_input", &Report::level_input)
      .def(
          "metric", [](const Report& r, const std::string& name) { return metric_value(r, name); }, py::arg("name"),
          "A metric as a float (flags 0/1, NaN when not evaluated).")
      .def(
          "to_dict",
          [](const Report& r) {
            py::dict d;
            for (const MetricInfo& i : metric_infos()) d[i.name.c_str()] = metric_py(r, i);
            d["hover_force"] = r.hover_force;
            d["tilt_max_azimuth"] = r.tilt_max_azimuth;
            d["tilt_omni_azimuth"] = r.tilt_omni_azimuth;
            py::list fails;
            for (const FailureCase& c : r.failures) fails.append(failure_dict(c));
            d["failures"] = fails;
            d["tilt_curve"] = py::dict(py::arg("psi") = r.tilt_psi, py::arg("delta") = r.tilt_delta);
            d["hover_direction"] = r.hover_direction;
            d["hover_input"] = r.hover_input;
            d["level_input"] = r.level_input;
            return d;
          },
          "Metrics (SI, radians) and details as plain Python values and arrays.");

  m.def(
      "analyze",
      [](const Platform& p, int failures, bool robust2, int tilt_samples, int tilt_grid, bool certify,
         const MetricNames& metrics, const OptionalRotorIndices& failed) {
        ReportOptions o;
        o.failed = to_indices(failed, static_cast<int>(p.rotors.size()), "failed");
        o.failures = failures;
        o.robust2 = robust2;
        o.tilt_samples = tilt_samples;
        o.tilt_grid = tilt_grid;
        o.certify = certify;
        o.metrics = to_names(metrics);
        const LongCall call;
        return analyze(p, o);
      },
      py::arg("platform"), py::arg("failures") = ReportOptions{}.failures, py::arg("robust2") = ReportOptions{}.robust2,
      py::arg("tilt_samples") = ReportOptions{}.tilt_samples, py::arg("tilt_grid") = ReportOptions{}.tilt_grid,
      py::arg("certify") = ReportOptions{}.certify, py::arg("metrics") = py::none(), py::arg("failed") = py::none(),
      R"doc(The full static analysis of a platform (docs/model.md sections 2-5).

failures     : list every failure set of size 1..failures (0, 1, 2)
robust2      : evaluate robust2 even when failures < 2
tilt_samples : points of the tilt curve over psi in [-pi, pi)
tilt_grid    : azimuths sampled beside tilt_max's exact candidates
certify      : exact-LP hover inputs
metrics      : names to evaluate (default: all); skips what they do not need
failed       : rotors (0-based) off for the whole analysis)doc");
}

}  // namespace gtmr_bindings
