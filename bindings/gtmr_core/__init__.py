"""gtmr_core - what can this multirotor do?

Exact static analysis of multirotors with tilted propellers: platforms, allocation
matrices, force/moment/wrench zonotopes, the zero-moment force polytope, hover and
tilt limits, rotor failures, design-space sweeps and the NMPC. SI units and
radians throughout; invalid input raises ValueError. Formulas and conventions:
docs/model.md.

The compiled API (gtmr_core._core, names as in the C++ library) is re-exported
here. The Python library adds, each imported on its own:

* gtmr_core.study - sweeps to an xarray.Dataset, optimisation of the design
* gtmr_core.plot  - matplotlib figures
* gtmr_core.io    - platform files, tables and datasets
"""

from gtmr_core import _core
from gtmr_core._core import *  # noqa: F403 - the compiled API under its C++ names

__version__: str = _core.__version__
__all__ = sorted(name for name in dir(_core) if not name.startswith("_"))
