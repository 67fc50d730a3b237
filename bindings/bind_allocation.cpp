// Wrench allocation under saturation (wrench_allocation.hpp, docs/model.md section 14).
// SI units and radians; inputs in unit input, rotors 0-based.
#include <string>

#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "gtmr/wrench_allocation.hpp"

namespace py = pybind11;
using namespace gtmr;

namespace gtmr_bindings {

namespace {

AllocationOptions allocation_options(const Platform& p, const OptionalRotorIndices& failed,
                                     const OptionalArrayLike& effort_weights, const OptionalArrayLike& reference,
                                     const OptionalArrayLike& wrench_weights, bool margin) {
  const long n = static_cast<long>(p.rotors.size());
  AllocationOptions o;
  o.failed = to_indices(failed, static_cast<int>(n), "failed");
  if (!effort_weights.is_none()) o.effort_weights = to_vector(effort_weights, n, "effort_weights");
  if (!reference.is_none()) o.reference = to_vector(reference, n, "reference");
  if (!wrench_weights.is_none()) o.wrench_weights = to_vector(wrench_weights, 6, "wrench_weights");
  o.margin = margin;
  return o;
}

Vec6 wrench_of(const ArrayLike& w) { return to_vector(w, 6, "wrench"); }

py::dict result_dict(const AllocationResult& r) {
  py::dict d;
  d["status"] = allocation_status_name(r.status);
  d["input"] = r.input;
  d["wrench"] = VecX(r.wrench);
  d["residual"] = VecX(r.residual);
  d["effort"] = r.effort;
  d["margin"] = r.margin;
  d["qp_status"] = r.qp_status;
  d["qp_iterations"] = r.qp_iterations;
  return d;
}

}  // namespace

void bind_allocation(py::module_& m) {
  py::class_<AllocationResult>(m, "AllocationResult", R"doc(
The allocation of one wrench (docs/model.md section 14).

status: "feasible_unique", "feasible" (a family of inputs) or "infeasible"; input [unit input]
(n, failed rotors 0); wrench = W input [N, N m] (the closest attainable wrench when
infeasible); residual = requested - achieved; effort = |input - u_ref|_R [unit input];
margin [unit input] (negative when infeasible, -inf when the wrench is not in Im W, NaN
without margin); qp_status (HPIPM's, 0 success; -1: CGAL's exact QP; -2: the exact LP's input, feasible only within the tolerance) and qp_iterations.)doc")
      .def_property_readonly("status", [](const AllocationResult& r) { return allocation_status_name(r.status); })
      .def_readonly("input", &AllocationResult::input)
      .def_property_readonly("wrench", [](const AllocationResult& r) { return VecX(r.wrench); })
      .def_property_readonly("residual", [](const AllocationResult& r) { return VecX(r.residual); })
      .def_readonly("effort", &AllocationResult::effort)
      .def_readonly("margin", &AllocationResult::margin)
      .def_readonly("qp_status", &AllocationResult::qp_status)
      .def_readonly("qp_iterations", &AllocationResult::qp_iterations)
      .def("to_dict", &result_dict, "The fields as a dict (arrays as numpy arrays).")
      .def("__repr__", [](const AllocationResult& r) {
        return std::string("AllocationResult(status='") + allocation_status_name(r.status) +
               "', margin=" + std::to_string(r.margin) + ")";
      });

  py::class_<WrenchAllocator>(m, "WrenchAllocator", R"doc(
A platform's wrench allocator, set up once (matrices, rank decisions, HPIPM workspaces), for
repeated calls such as a controller's. Options as in allocate(); margin=False skips the exact
LP (feasibility then comes from HPIPM alone and margin is NaN).)doc")
      .def(py::init([](const Platform& p, const OptionalRotorIndices& failed, const OptionalArrayLike& effort_weights,
                       const OptionalArrayLike& reference, const OptionalArrayLike& wrench_weights, bool margin) {
             return WrenchAllocator(p,
                                    allocation_options(p, failed, effort_weights, reference, wrench_weights, margin));
           }),
           py::arg("platform"), py::kw_only(), py::arg("failed") = py::none(), py::arg("effort_weights") = py::none(),
           py::arg("reference") = py::none(), py::arg("wrench_weights") = py::none(), py::arg("margin") = true)
      .def(
          "allocate",
          [](WrenchAllocator& a, const ArrayLike& w) {
            const Vec6 wrench = wrench_of(w);
            const py::gil_scoped_release release;
            return a.allocate(wrench);
          },
          py::arg("wrench"), "The allocation of wrench = [fx, fy, fz, tx, ty, tz] [N, N m] (body frame).")
      .def_property_readonly("rotors", &WrenchAllocator::rotors);

  m.def(
      "allocate",
      [](const Platform& p, const ArrayLike& w, const OptionalRotorIndices& failed,
         const OptionalArrayLike& effort_weights, const OptionalArrayLike& reference,
         const OptionalArrayLike& wrench_weights, bool margin) {
        const AllocationOptions o = allocation_options(p, failed, effort_weights, reference, wrench_weights, margin);
        const Vec6 wrench = wrench_of(w);
        const py::gil_scoped_release release;
        return allocate(p, wrench, o);
      },
      py::arg("platform"), py::arg("wrench"), py::kw_only(), py::arg("failed") = py::none(),
      py::arg("effort_weights") = py::none(), py::arg("reference") = py::none(), py::arg("wrench_weights") = py::none(),
      py::arg("margin") = true,
      R"doc(Wrench allocation under saturation (docs/model.md section 14).

The input 0 <= u <= u_max (failed rotors, 0-based, at 0) producing the body wrench
w = [f (N); m (N m)] with the least effort |u - reference|_R (R = effort_weights, default
ones; reference default zeros); when w is not attainable, the attainable wrench closest to it
in sum_k q_k (w - W u)_k^2 (q = wrench_weights, default [1, 1, 1, 1/l^2, 1/l^2, 1/l^2],
l = characteristic_length) and the input producing it. margin=True decides feasibility and
computes the margin with CGAL's exact LP.)doc");
  m.def("hover_wrench", &hover_wrench, py::arg("platform"), py::arg("roll"), py::arg("pitch"),
        "The static-hover wrench [f_h R^T e3; 0] at roll, pitch [rad] (R = Ry(pitch) Rx(roll)).");
  m.def(
      "allocation_option_limits", [] { return limits_dict(allocation_option_limits()); },
      "The accepted entries of effort_weights, reference and wrench_weights (name -> OptionLimit).");
}

}  // namespace gtmr_bindings
