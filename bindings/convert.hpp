// Argument conversion with ValueError (not TypeError) for wrong shapes, so that
// every bad input reaches the user the same way.
#pragma once

#include <optional>
#include <string>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "gtmr/platform.hpp"
#include "gtmr/types.hpp"
#include "typed_objects.hpp"

namespace gtmr_bindings {

namespace py = pybind11;

// A (rows x cols) matrix from any array-like; rows or cols < 0 accept any size.
gtmr::MatX to_matrix(const py::handle& obj, long rows, long cols, const std::string& name);
// A length-n vector from a scalar (broadcast) or an array-like of length n.
gtmr::VecX to_vector(const py::handle& obj, long n, const std::string& name);
// Index list (0-based) of failed rotors from an iterable of ints.
std::vector<int> to_indices(const py::handle& obj, int n, const std::string& name);
// An inertia from None (the fallback), a length-3 diagonal or a 3x3 matrix.
gtmr::Mat3 to_inertia(const py::object& inertia, const gtmr::Mat3& fallback);
// The GTMR parameters of make_gtmr's keyword arguments (mass None: from thrust_to_weight).
gtmr::GtmrSpec to_gtmr_spec(int n, double alpha, double beta, double arm_length, double c_f, double kappa, double u_max,
                            const py::object& mass, double thrust_to_weight, const py::object& inertia, double g);

// An option table as a dict name -> OptionLimit, in the table's order (bind_options.cpp).
py::dict limits_dict(const gtmr::OptionLimits& limits);

// The fields of a Platform as a tuple of arrays and numbers (pickling, serialisation of
// sweep grids), and back; the round trip is exact.
py::tuple platform_state(const gtmr::Platform& platform);
gtmr::Platform platform_from_state(const py::tuple& state);

}  // namespace gtmr_bindings
