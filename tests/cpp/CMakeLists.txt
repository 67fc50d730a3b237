find_package(Catch2 REQUIRED)  # Debian's catch2 (2.x)

add_executable(gtmr_tests
  test_main.cpp
  test_platform.cpp
  test_polytope.cpp
  test_hover.cpp
  test_sweep.cpp
  test_interrupt.cpp
)
target_link_libraries(gtmr_tests PRIVATE gtmr Catch2::Catch2)
# Catch2's main is its whole implementation, test infrastructure rather than code under
# test: unoptimised and uninstrumented it compiles in a sixth of the sanitizer build's time.
set_source_files_properties(test_main.cpp PROPERTIES COMPILE_OPTIONS "-O0;-fno-sanitize=all")
target_compile_options(gtmr_tests PRIVATE -Wall -Wextra)
if(TARGET gtmr_nmpc)
  target_sources(gtmr_tests PRIVATE test_nmpc.cpp test_allocation.cpp)
  target_link_libraries(gtmr_tests PRIVATE gtmr_nmpc)
endif()
# One CTest test, the whole executable: Catch2 names every failing test case and assertion
# in the output. (Registering each test case as well ran every test twice, and a name CTest
# cannot parse could hide a failure.)
add_test(NAME gtmr_tests COMMAND gtmr_tests)
