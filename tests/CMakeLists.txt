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
