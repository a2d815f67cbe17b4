cmake_minimum_required(VERSION 3.20)
project(dst VERSION 0.1.0 LANGUAGES C CXX)

# Release by default: the engine is useless at -O0 speed.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(DST_NATIVE "Compile the engine with -march=native" ON)
option(DST_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(DST_OPENMP "Enable OpenMP inside one run (useful only at large N)" ON)
option(DST_FUZZ "Build libFuzzer targets (needs clang)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(DST_FUZZ)
  # coverage feedback for libFuzzer in every library the targets link, plus ASan+UBSan
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(DST_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(yaml-cpp REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Ceres REQUIRED)
find_package(GSL REQUIRED)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
if(DST_OPENMP)
  find_package(OpenMP)
endif()

# The version string recorded in every output file: `git describe`, -dirty when
# code (anything outside results/) differs from the commit; regenerated at build
# time (not configure time) so it never goes stale.
add_custom_target(dst_version_header ALL
  COMMAND ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${CMAKE_BINARY_DIR}/generated/dst/version.hpp
          -P ${CMAKE_SOURCE_DIR}/cmake/git_version.cmake
  BYPRODUCTS ${CMAKE_BINARY_DIR}/generated/dst/version.hpp
  COMMENT "Recording git describe")

enable_testing()

# CTest labels: unit (fast), validation (physics, scaled by DST_VALIDATION_SCALE),
# integration (CLI end to end), slurm (needs a local Slurm).
include(GoogleTest)

add_subdirectory(common)
add_subdirectory(engine)
add_subdirectory(sweep)
add_subdirectory(fitter)
add_subdirectory(app)
add_subdirectory(bench)
add_subdirectory(tests)
if(DST_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
