// Argument conversion with ValueError (not TypeError) for wrong shapes, so that
// every bad input reaches the user the same way.
#pragma once

#include <optional>
#include <string>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "gtmr/types.hpp"

namespace gtmr_bindings {

namespace py = pybind11;

// A (rows x cols) matrix from any array-like; rows or cols < 0 accept any size.
gtmr::MatX to_matrix(const py::handle& obj, long rows, long cols, const std::string& name);
// A length-n vector from a scalar (broadcast) or an array-like of length n.
gtmr::VecX to_vector(const py::handle& obj, long n, const std::string& name);
// Index list (0-based) of failed rotors from an iterable of ints.
std::vector<int> to_indices(const py::handle& obj, int n, const std::string& name);

}  // namespace gtmr_bindings
