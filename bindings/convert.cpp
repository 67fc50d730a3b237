#include "convert.hpp"

#include <limits>
#include <stdexcept>

namespace gtmr_bindings {

namespace {

py::array_t<double> as_array(const py::handle& obj, const std::string& name) {
  try {
    return py::array_t < double, py::array::c_style | py::array::forcecast > ::ensure(obj);
  } catch (const py::error_already_set&) {}
  throw py::value_error(name + ": expected an array of numbers");
}

}  // namespace

gtmr::MatX to_matrix(const py::handle& obj, long rows, long cols, const std::string& name) {
  py::array_t<double> a = as_array(obj, name);
  if (!a) {
    PyErr_Clear();
    throw py::value_error(name + ": expected an array of numbers");
  }
  if (a.ndim() != 2 || (rows >= 0 && a.shape(0) != rows) || (cols >= 0 && a.shape(1) != cols)) {
    std::string want = "(" + (rows >= 0 ? std::to_string(rows) : std::string("n")) + ", " +
                       (cols >= 0 ? std::to_string(cols) : std::string("m")) + ")";
    std::string got = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) got += (i ? ", " : "") + std::to_string(a.shape(i));
    got += a.ndim() == 1 ? ",)" : ")";
    throw py::value_error(name + " has shape " + got + ": expected shape " + want);
  }
  gtmr::MatX out(a.shape(0), a.shape(1));
  auto r = a.unchecked<2>();
  for (py::ssize_t i = 0; i < a.shape(0); ++i)
    for (py::ssize_t j = 0; j < a.shape(1); ++j) out(i, j) = r(i, j);
  return out;
}

gtmr::VecX to_vector(const py::handle& obj, long n, const std::string& name) {
  py::array_t<double> a = as_array(obj, name);
  if (!a) {
    PyErr_Clear();
    throw py::value_error(name + ": expected a number or an array of numbers");
  }
  if (a.ndim() == 0) return gtmr::VecX::Constant(n, *a.data());
  if (a.ndim() != 1 || (n >= 0 && a.shape(0) != n))
    throw py::value_error(name + ": expected a number or an array of length " + std::to_string(n));
  gtmr::VecX out(a.shape(0));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) out[i] = a.data()[i];
  return out;
}

std::vector<int> to_indices(const py::handle& obj, int n, const std::string& name) {
  std::vector<int> out;
  if (obj.is_none()) return out;
  if (!py::isinstance<py::iterable>(obj)) throw py::value_error(name + ": expected a list of rotor indices");
  for (py::handle item : obj) {
    if (!py::isinstance<py::int_>(item) || py::isinstance<py::bool_>(item))
      throw py::value_error(name + ": expected integer rotor indices in 0.." + std::to_string(n - 1));
    const long i = item.cast<long>();
    if (i < 0 || i >= n)
      throw py::value_error(name + " contains " + std::to_string(i) + ": expected rotor indices in 0.." +
                            std::to_string(n - 1));
    out.push_back(static_cast<int>(i));
  }
  return out;
}

gtmr::Mat3 to_inertia(const py::object& inertia, const gtmr::Mat3& fallback) {
  if (inertia.is_none()) return fallback;
  auto a = py::array_t<double, py::array::forcecast>::ensure(inertia);
  if (a && a.ndim() == 1) return to_vector(inertia, 3, "inertia").asDiagonal();
  return to_matrix(inertia, 3, 3, "inertia");
}

gtmr::GtmrSpec to_gtmr_spec(int n, double alpha, double beta, double arm_length, double c_f, double kappa, double u_max,
                            const py::object& mass, double thrust_to_weight, const py::object& inertia, double g) {
  gtmr::GtmrSpec s;
  s.n = n;
  s.alpha = alpha;
  s.beta = beta;
  s.arm_length = arm_length;
  s.c_f = c_f;
  s.kappa = kappa;
  s.u_max = u_max;
  // NaN means "from thrust_to_weight", so a given mass must be a positive number.
  s.mass = mass.is_none() ? std::numeric_limits<double>::quiet_NaN() : mass.cast<double>();
  if (!mass.is_none()) gtmr::check(gtmr::find_limit(gtmr::gtmr_spec_limits(), "mass"), s.mass);
  s.thrust_to_weight = thrust_to_weight;
  s.inertia = to_inertia(inertia, s.inertia);
  s.g = g;
  return s;
}

}  // namespace gtmr_bindings
