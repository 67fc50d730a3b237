cmake_minimum_required(VERSION 3.18...4.5)
# One version: pyproject.toml's, handed over by scikit-build-core; plain CMake builds
# read it from pyproject.toml themselves.
if(DEFINED SKBUILD_PROJECT_VERSION)
  set(GTMR_VERSION "${SKBUILD_PROJECT_VERSION}")
else()
  file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml" _version_line REGEX "^version = ")
  string(REGEX REPLACE "^version = \"([^\"]+)\".*" "\\1" GTMR_VERSION "${_version_line}")
endif()
string(REGEX MATCH "^[0-9]+(\\.[0-9]+)*" _numeric_version "${GTMR_VERSION}")  # CMake wants numbers only
project(gtmr VERSION ${_numeric_version} LANGUAGES CXX)

# Build options. `pip install .` (scikit-build-core) turns the Python module on;
# a plain CMake build gives the C++ library and, with GTMR_BUILD_TESTS, its tests.
option(GTMR_BUILD_PYTHON "Build the pybind11 module gtmr_core" OFF)
option(GTMR_BUILD_TESTS "Build the C++ unit tests (ctest)" OFF)
option(GTMR_BUILD_NMPC "Build the NMPC simulation (needs the Python package casadi at build time)" ON)
option(GTMR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(GTMR_BUILD_FUZZ "Build the libFuzzer target tests/fuzz (needs clang)" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

if(GTMR_BUILD_FUZZ)
  # Coverage instrumentation for libFuzzer in every target, sanitizers on.
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

if(GTMR_SANITIZE)
  # -O1 (after the build type's -O3, so it wins): what the sanitizers recommend, and it halves
  # the compile time of the CGAL-heavy sources.
  add_compile_options(-O1 -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  # GCC's flow analysis under ASan flags libstdc++'s std::function in <regex> (pulled in by
  # Catch2) as maybe-uninitialized; a known false positive of instrumented builds only.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
  add_link_options(-fsanitize=address,undefined)
endif()

# Dependencies come from Debian: libeigen3-dev, libcgal-dev (with GMP, MPFR, Boost).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
set(CMAKE_POLICY_DEFAULT_CMP0167 NEW)  # CGAL finds Boost through Boost's own CMake config
set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
find_package(CGAL REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(cpp)

if(GTMR_BUILD_PYTHON)
  add_subdirectory(bindings)
endif()

if(GTMR_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()

if(GTMR_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
