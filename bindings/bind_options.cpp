// The accepted values of options (option_limits.hpp): the OptionLimit type and the
// tables of the option types that are no class in Python (make_gtmr, analyze, sweep).
// The classes expose theirs as a static limits() (NmpcOptions, SimulationOptions,
// Platform, SweepGrid), each a dict name -> OptionLimit in the table's order.
#include <cmath>
#include <string>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "gtmr/option_limits.hpp"
#include "gtmr/platform.hpp"
#include "gtmr/report.hpp"
#include "gtmr/sweep.hpp"

namespace py = pybind11;
using namespace gtmr;

namespace gtmr_bindings {

py::dict limits_dict(const OptionLimits& limits) {
  py::dict d;
  for (const OptionLimit& l : limits) d[py::str(l.name)] = l;
  return d;
}

namespace {

std::string limit_repr(const OptionLimit& l) {
  std::string s = "OptionLimit('" + l.name + "': " + expected_text(l);
  if (!l.description.empty()) s += "; " + l.description;
  return s + ")";
}

}  // namespace

void bind_option_limits(py::module_& m) {
  py::class_<OptionLimit>(m, "OptionLimit", R"doc(
The accepted values of one option, from the C++ table its validator reads (option_limits.hpp).

name                 the option (field or keyword) name
min, max             bounds (inf: none; NaN for word options)
min_open, max_open   whether the bound itself is excluded
integer              an integer within [min, max]
values               when non-empty: exactly one of these numbers
choices              when non-empty: a word option, one of these
unit                 SI unit of the bounds ("" when none or per component)
description          what the option is
expected             the accepted values in words, as in the ValueError messages
)doc")
      .def_readonly("name", &OptionLimit::name)
      .def_readonly("min", &OptionLimit::min)
      .def_readonly("max", &OptionLimit::max)
      .def_readonly("min_open", &OptionLimit::min_open)
      .def_readonly("max_open", &OptionLimit::max_open)
      .def_readonly("integer", &OptionLimit::integer)
      .def_readonly("values", &OptionLimit::values)
      .def_readonly("choices", &OptionLimit::choices)
      .def_readonly("unit", &OptionLimit::unit)
      .def_readonly("description", &OptionLimit::description)
      .def_property_readonly("expected", &expected_text, "The accepted values in words.")
      .def(
          "accepts",
          [](const OptionLimit& l, const OptionValue& v) {
            if (py::isinstance<py::str>(v)) return accepts(l, v.cast<std::string>());
            if (!l.choices.empty()) return false;
            return accepts(l, v.cast<double>());
          },
          py::arg("value"), "Whether the validator accepts the value (a number, or a word for a word option).")
      .def(
          "check",
          [](const OptionLimit& l, const OptionValue& v, const std::string& label) {
            if (py::isinstance<py::str>(v))
              check(l, v.cast<std::string>(), label);
            else
              check(l, v.cast<double>(), label);
          },
          py::arg("value"), py::arg("label") = "",
          "Raise ValueError 'label = value: expected ...' (label: the name) unless accepted.")
      .def("__repr__", &limit_repr);

  m.def(
      "gtmr_spec_limits", [] { return limits_dict(gtmr_spec_limits()); },
      "The accepted values of make_gtmr's parameters (and SweepGrid's fixed ones): name -> OptionLimit.");
  m.def(
      "report_option_limits", [] { return limits_dict(report_option_limits()); },
      "The accepted values of analyze()'s numeric options: name -> OptionLimit.");
  m.def(
      "sweep_option_limits", [] { return limits_dict(sweep_option_limits()); },
      "The accepted values of sweep()'s numeric options: name -> OptionLimit.");
}

}  // namespace gtmr_bindings
