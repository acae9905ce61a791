cmake_minimum_required(VERSION 3.25)
project(quadtune VERSION 0.1.0 LANGUAGES CXX)

# quadtune: tunes and certifies DOB-DSC quadrotor controller gains (Ha & Park).
# Every dependency is a Debian 12 package; nothing is downloaded at configure time.

option(QUADTUNE_WERROR "Treat compiler warnings as errors" OFF)
option(QUADTUNE_BUILD_BENCHMARKS "Build the Google Benchmark suite under tests/bench" ON)
option(QUADTUNE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(QUADTUNE_FUZZ "Build only the libFuzzer targets of tests/fuzz (clang; implies QUADTUNE_SANITIZE)" OFF)
option(QUADTUNE_MPI "Build with MPI (Open MPI: libopenmpi-dev) to run under mpirun/srun (docs/cluster.md)" OFF)

include(CTest)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
if(QUADTUNE_MPI)
  # The C API from C++ (MPI_CXX_SKIP_MPICXX: not the deprecated C++ bindings).
  set(MPI_CXX_SKIP_MPICXX ON)
  find_package(MPI REQUIRED COMPONENTS CXX)
endif()

add_library(quadtune_build_options INTERFACE)
add_library(quadtune::build_options ALIAS quadtune_build_options)
target_compile_features(quadtune_build_options INTERFACE cxx_std_20)
# Designated initialisers leave defaulted members out on purpose (-Wmissing-field-initializers);
# -Wrestrict misfires on std::string concatenation in GCC 12 (GCC bug 105651; GCC only).
target_compile_options(quadtune_build_options INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wno-missing-field-initializers $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>
  $<$<BOOL:${QUADTUNE_WERROR}>:-Werror>)
# Sanitizers halt at the first report (-fno-sanitize-recover=all: UBSan too), so a finding
# fails the test that ran into it (README "Reliability").
if(QUADTUNE_SANITIZE OR QUADTUNE_FUZZ)
  target_compile_options(quadtune_build_options INTERFACE -fsanitize=address,undefined
    -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(quadtune_build_options INTERFACE -fsanitize=address,undefined)
endif()
if(QUADTUNE_FUZZ)
  # Coverage instrumentation for libFuzzer; tests/fuzz links its targets with -fsanitize=fuzzer.
  target_compile_options(quadtune_build_options INTERFACE -fsanitize=fuzzer-no-link)
endif()

add_subdirectory(src)
if(BUILD_TESTING)
  include(cmake/QuadtuneTesting.cmake)
  add_subdirectory(tests)
endif()
