# Benchmarks (SIGHTLINE_BUILD_BENCH=ON). Speed is measured here, never in unit tests. Each
# benchmark is added only when the stage libraries it needs are part of the build.
if(TARGET sightline_raycast)
  # A plain executable printing JSON (median rays/s per strategy); it reaches the private
  # strategy switch in src/raycast/embree_baseline.hpp, so the baseline uses the same scene.
  add_executable(bench_raycast bench_raycast.cpp)
  target_include_directories(bench_raycast PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(bench_raycast PRIVATE SIGHTLINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(bench_raycast PRIVATE sightline_raycast sightline_core sightline_warnings)
endif()
if(TARGET sightline_visibility AND TARGET sightline_mesh)
  add_executable(bench_simulation bench_simulation.cpp)
  target_compile_definitions(bench_simulation PRIVATE SIGHTLINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(bench_simulation PRIVATE sightline_visibility sightline_mesh sightline_sampling
                                                 sightline_raycast sightline_warnings)
endif()
if(TARGET sightline_robot)
  include(${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists_ik.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists_cell.cmake)
endif()
if(TARGET sightline_tour)
  add_executable(bench_tour bench_tour.cpp)
  target_link_libraries(bench_tour PRIVATE sightline_tour sightline_core sightline_warnings)
endif()
if(TARGET sightline_planner)
  add_executable(bench_cover bench_cover.cpp)
  target_link_libraries(bench_cover PRIVATE sightline_planner sightline_warnings)
endif()
if(TARGET sightline_viewer)
  # The viewer's targets (docs/viewer.md): file size, first frame in chromium, render vs simulation.
  add_executable(bench_viewer bench_viewer.cpp)
  target_link_libraries(bench_viewer PRIVATE sightline_viewer fmt::fmt sightline_warnings)
endif()
