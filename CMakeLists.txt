cmake_minimum_required(VERSION 3.25)
project(sightline VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SIGHTLINE_BUILD_TESTS "Build the unit tests" ON)
option(SIGHTLINE_BUILD_BENCH "Build the benchmarks" ON)
option(SIGHTLINE_BUILD_BASELINES "Build the VTK-based baselines of the paper" ON)
option(SIGHTLINE_BUILD_FUZZERS "Build the libFuzzer harnesses (clang; scripts/fuzz.sh)" OFF)
option(SIGHTLINE_BUILD_PYTHON "Build the Python module (pybind11; pass -DPython_EXECUTABLE=/usr/bin/python3)" ON)

include(cmake/Dependencies.cmake)

# Common warning flags for project targets (not third-party headers).
add_library(sightline_warnings INTERFACE)
target_compile_options(sightline_warnings INTERFACE -Wall -Wextra -Wpedantic -Wno-unused-parameter)

# Stages of the pipeline, in order. Each one is a static library sightline_<stage> built from
# src/<stage>/, with its public headers in include/sightline/<stage>/.
set(SIGHTLINE_STAGES core io mesh cad sampling sensor raycast visibility viewpoints cover tour robot
    motion baselines planner pipeline viewer scan check)
foreach(stage IN LISTS SIGHTLINE_STAGES)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/${stage}/CMakeLists.txt)
    add_subdirectory(src/${stage})
  endif()
endforeach()

add_subdirectory(apps/sightline)

# The Python module (python/, docs/python.md), when pybind11 and the interpreter are found.
if(SIGHTLINE_BUILD_PYTHON)
  find_package(Python 3 COMPONENTS Interpreter Development.Module)
  if(Python_FOUND)
    find_package(pybind11 CONFIG)
  endif()
  if(Python_FOUND AND pybind11_FOUND)
    if(SIGHTLINE_BUILD_TESTS)
      enable_testing()
    endif()
    add_subdirectory(python)
  else()
    message(STATUS "sightline: no Python module (needs python3-dev and pybind11-dev)")
  endif()
endif()

if(SIGHTLINE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SIGHTLINE_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
if(SIGHTLINE_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
