find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

pybind11_add_module(gtmr_core
  module.cpp
  bind_platform.cpp
  convert.cpp
  bind_geometry.cpp
  bind_analysis.cpp
  bind_sweep.cpp
)
target_link_libraries(gtmr_core PRIVATE gtmr)
target_compile_options(gtmr_core PRIVATE -Wall -Wextra)

install(TARGETS gtmr_core DESTINATION .)
install(FILES gtmr_core.pyi DESTINATION .)
