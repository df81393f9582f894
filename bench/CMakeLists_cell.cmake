# Reachable-viewpoint benchmark (owned by the robot cell). Include from bench/CMakeLists.txt,
# inside if(TARGET sightline_robot):
#   include(${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists_cell.cmake)
add_executable(bench_reachability ${CMAKE_CURRENT_LIST_DIR}/bench_reachability.cpp)
target_compile_definitions(bench_reachability PRIVATE SIGHTLINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(bench_reachability PRIVATE sightline_robot sightline_mesh sightline_warnings)
