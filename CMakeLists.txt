cmake_minimum_required(VERSION 3.25)
project(pitlab VERSION 0.1.0 DESCRIPTION "UAV photogrammetry accuracy simulator" LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(PITLAB_BUILD_TESTS "Build the GoogleTest suite" ON)
# Off by default: CI and the README build the tests only (the 25-minute budget); bench/run and the
# peer scripts configure their build with -DPITLAB_BUILD_BENCH=ON.
option(PITLAB_BUILD_BENCH "Build the Google Benchmark executables" OFF)
# libFuzzer targets of the parsers (tests/fuzz; clang only, scripts/fuzz configures it).
option(PITLAB_FUZZ "Build the libFuzzer targets" OFF)
# Tests and the CLI's argument wiring are compiled at -O1: their time goes into parsing and
# optimising header-heavy code (CLI11, GoogleTest, Eigen, CGAL), not into running it; the libraries
# that do the work stay at the build type's -O3. Measured: -O3 17.4 s, -O1 13.3 s for one CLI
# source; precompiled headers saved under 10 % per source and cost more than that on the light ones.
set(PITLAB_WIRING_OPT -O1 CACHE STRING "Optimisation of tests and cli/ (the libraries use the build type's)")

# Debian 12 ships GeographicLib's CMake support only as a find module.
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)

# Warnings as errors on pitlab's own code only: dependencies come in as SYSTEM includes.
add_library(pitlab_warnings INTERFACE)
target_compile_options(pitlab_warnings INTERFACE -Wall -Wextra -Wpedantic -Werror)
if(PITLAB_FUZZ)
  # The warnings gate is GCC's (the CI build); clang's differ, and the fuzz build is not the gate.
  target_compile_options(pitlab_warnings INTERFACE -Wno-error)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(GeographicLib REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(GDAL CONFIG REQUIRED)
find_package(PROJ CONFIG REQUIRED)  # EPSG CRSs beyond WGS84 / UTM / ENU (core/src/proj_crs.cpp)
find_package(CGAL REQUIRED)
find_package(TBB REQUIRED)
find_package(Threads REQUIRED)

add_subdirectory(core)
add_subdirectory(scenes)
add_subdirectory(sim)
add_subdirectory(estimators)
add_subdirectory(validation)
add_subdirectory(reports)
add_subdirectory(cli)

if(PITLAB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PITLAB_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(PITLAB_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
