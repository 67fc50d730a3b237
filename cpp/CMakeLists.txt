add_library(gtmr STATIC
  src/platform.cpp
  src/allocation.cpp
  src/zonotope.cpp
  src/polytope.cpp
  src/zero_moment.cpp
  src/hover.cpp
  src/failure.cpp
  src/metrics.cpp
  src/report.cpp
  src/dynamics.cpp
  src/sweep.cpp
)
target_include_directories(gtmr PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(gtmr PUBLIC Eigen3::Eigen CGAL::CGAL Threads::Threads)
target_compile_options(gtmr PRIVATE -Wall -Wextra)
add_library(gtmr::gtmr ALIAS gtmr)

if(GTMR_BUILD_NMPC)
  add_subdirectory(nmpc)  # target gtmr_nmpc: generated model + HPIPM solver
endif()
