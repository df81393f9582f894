# OPW inverse-kinematics benchmark (owned by the robot stage). Include from bench/CMakeLists.txt:
#   include(${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists_ik.cmake)
add_executable(bench_ik ${CMAKE_CURRENT_LIST_DIR}/bench_ik.cpp)
target_link_libraries(bench_ik PRIVATE sightline_robot benchmark::benchmark sightline_warnings)
