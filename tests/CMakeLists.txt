# Shared test helpers (tests/testing/), then one folder of tests per stage.
add_library(sightline_testing INTERFACE)
target_include_directories(sightline_testing INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(sightline_testing INTERFACE
  SIGHTLINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

foreach(stage IN LISTS SIGHTLINE_STAGES ITEMS cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/CMakeLists.txt)
    add_subdirectory(${stage})
  endif()
endforeach()

# Layering enforced by the build: a file compiled with the io stage's include roots (io and its
# public dependency core) can include io's headers but not those of an undeclared stage.
get_target_property(eigen_includes Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
set(layering_flags -std=c++20 -fsyntax-only -I${CMAKE_BINARY_DIR}/include_roots/io
    -I${CMAKE_BINARY_DIR}/include_roots/core)
foreach(dir IN LISTS eigen_includes)
  list(APPEND layering_flags -I${dir})
endforeach()
add_test(NAME Layering.DeclaredStageCompiles
         COMMAND ${CMAKE_CXX_COMPILER} ${layering_flags}
                 ${CMAKE_CURRENT_SOURCE_DIR}/layering/io_includes_io.cpp)
add_test(NAME Layering.UndeclaredStageFailsToCompile
         COMMAND ${CMAKE_CXX_COMPILER} ${layering_flags}
                 ${CMAKE_CURRENT_SOURCE_DIR}/layering/io_includes_sampling.cpp)
set_tests_properties(Layering.UndeclaredStageFailsToCompile PROPERTIES PASS_REGULAR_EXPRESSION
                     "sightline/sampling/surface_points.hpp: No such file")
