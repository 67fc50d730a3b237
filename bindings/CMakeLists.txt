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

if(TARGET gtmr_nmpc)  # NMPC: HPIPM/BLASFEO from the installed casadi package, next to gtmr_core
  target_sources(gtmr_core PRIVATE bind_nmpc.cpp)
  target_link_libraries(gtmr_core PRIVATE gtmr_nmpc)
  target_compile_definitions(gtmr_core PRIVATE GTMR_WITH_NMPC)
  set_target_properties(gtmr_core PROPERTIES INSTALL_RPATH "${GTMR_NMPC_INSTALL_RPATH}" BUILD_RPATH "${GTMR_CASADI_DIR}")
endif()

install(TARGETS gtmr_core DESTINATION .)
install(FILES gtmr_core.pyi DESTINATION .)
