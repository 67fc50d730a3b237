// gtmr_core: Python bindings of the gtmr C++ library. Names mirror the C++ API;
// SI units and radians; std::invalid_argument becomes ValueError.
#include "bindings.hpp"

PYBIND11_MODULE(gtmr_core, m) {
  m.doc() =
      "gtmr_core - exact static analysis of multirotors with tilted propellers.\n\n"
      "Platforms, allocation matrices, force/moment/wrench zonotopes, the zero-moment\n"
      "force polytope, hover and tilt limits, rotor failures and design-space sweeps.\n"
      "SI units and radians throughout; invalid input raises ValueError.";
  gtmr_bindings::bind_platform(m);
  gtmr_bindings::bind_geometry(m);
  gtmr_bindings::bind_analysis(m);
#ifdef GTMR_WITH_NMPC
  gtmr_bindings::bind_nmpc(m);
#endif
  gtmr_bindings::bind_sweep(m);
}
