find_package(Catch2 REQUIRED)  # Debian's catch2 (2.x)
include(Catch)

add_executable(gtmr_tests
  test_main.cpp
  test_platform.cpp
  test_polytope.cpp
  test_hover.cpp
  test_sweep.cpp
)
target_link_libraries(gtmr_tests PRIVATE gtmr Catch2::Catch2)
target_compile_options(gtmr_tests PRIVATE -Wall -Wextra)
catch_discover_tests(gtmr_tests)
