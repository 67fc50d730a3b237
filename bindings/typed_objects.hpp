// Python objects that the bindings convert themselves (with a ValueError naming the
// argument, convert.hpp) but that signatures and the stub (gtmr_core/_core.pyi) should
// name by what they accept instead of `typing.Any`. Each is a py::object that accepts
// every Python object on the way in: the type hint documents, the conversion decides.
#pragma once

#include <pybind11/pybind11.h>

namespace gtmr_bindings {

inline bool accept_any(PyObject* /*object*/) { return true; }

}  // namespace gtmr_bindings

#define GTMR_TYPED_OBJECT(Name, hint)                           \
  namespace gtmr_bindings {                                     \
  class Name : public pybind11::object {                        \
   public:                                                      \
    PYBIND11_OBJECT_DEFAULT(Name, pybind11::object, accept_any) \
  };                                                            \
  }                                                             \
  namespace pybind11::detail {                                  \
  template <>                                                   \
  struct handle_type_name<gtmr_bindings::Name> {                \
    static constexpr auto name = const_name(hint);              \
  };                                                            \
  }

GTMR_TYPED_OBJECT(ArrayLike, "numpy.typing.ArrayLike")
GTMR_TYPED_OBJECT(OptionalArrayLike, "numpy.typing.ArrayLike | None")
GTMR_TYPED_OBJECT(RotorIndices, "collections.abc.Iterable[int]")
GTMR_TYPED_OBJECT(OptionalRotorIndices, "collections.abc.Iterable[int] | None")
GTMR_TYPED_OBJECT(OptionalFailureSets, "collections.abc.Iterable[collections.abc.Iterable[int]] | None")
GTMR_TYPED_OBJECT(OptionalFloat, "float | None")
GTMR_TYPED_OBJECT(OptionalIndex, "int | None")
GTMR_TYPED_OBJECT(OptionalPlatform, "Platform | None")
GTMR_TYPED_OBJECT(MetricNames, "str | collections.abc.Iterable[str] | None")
GTMR_TYPED_OBJECT(OptionValue, "float | str")
GTMR_TYPED_OBJECT(SweepAxes,
                  "collections.abc.Mapping[str, numpy.typing.ArrayLike] | "
                  "collections.abc.Iterable[tuple[str, numpy.typing.ArrayLike]]")
// progress(done, total); a simulation stops when it returns False, a sweep ignores the result.
GTMR_TYPED_OBJECT(SimulationProgressCallback, "collections.abc.Callable[[int, int], bool | None] | None")
GTMR_TYPED_OBJECT(SweepProgressCallback, "collections.abc.Callable[[int, int], None] | None")
GTMR_TYPED_OBJECT(OptionalFlag, "bool | None")
GTMR_TYPED_OBJECT(HoverLpResult, "tuple[float, numpy.typing.NDArray[numpy.float64]] | tuple[None, None]")

#undef GTMR_TYPED_OBJECT
