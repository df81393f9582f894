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
if(TARGET sightline_sampling)
  # Poisson-disk sampling at scale (docs/performance.md, cost model): the batched pass against the
  # plain sequential one, rebuilt here from the private internals in src/sampling/.
  add_executable(bench_sampling bench_sampling.cpp)
  target_include_directories(bench_sampling PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(bench_sampling PRIVATE SIGHTLINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(bench_sampling PRIVATE sightline_sampling sightline_mesh sightline_core
                                               sightline_warnings)
endif()
if(TARGET sightline_pipeline)
  add_executable(bench_simulation bench_simulation.cpp)
  target_compile_definitions(bench_simulation PRIVATE SIGHTLINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(bench_simulation PRIVATE sightline_pipeline sightline_warnings)
  # The packet order of the simulation's rays (docs/raycast.md): the private strategy switch.
  add_executable(bench_ray_order bench_ray_order.cpp)
  target_include_directories(bench_ray_order PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(bench_ray_order PRIVATE SIGHTLINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(bench_ray_order PRIVATE sightline_pipeline sightline_raycast
                                                sightline_warnings)
endif()
if(TARGET sightline_pipeline AND TARGET sightline_cad)
  # CAD input's cost against its STL (docs/cad.md): a generated STEP part, tessellated and planned.
  add_executable(bench_cad bench_cad.cpp)
  target_compile_definitions(bench_cad PRIVATE SIGHTLINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(bench_cad PRIVATE sightline_pipeline sightline_cad fmt::fmt sightline_warnings)
endif()
if(TARGET sightline_robot)
  include(${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists_ik.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/CMakeLists_cell.cmake)
endif()
if(TARGET sightline_tour)
  add_executable(bench_tour bench_tour.cpp)
  target_link_libraries(bench_tour PRIVATE sightline_tour sightline_core sightline_warnings)
endif()
if(TARGET sightline_pipeline)
  add_executable(bench_cover bench_cover.cpp)
  target_link_libraries(bench_cover PRIVATE sightline_pipeline sightline_warnings)
endif()
if(TARGET sightline_viewer)
  # The viewer's targets (docs/viewer.md): file size, first frame in chromium, render vs simulation.
  add_executable(bench_viewer bench_viewer.cpp)
  target_link_libraries(bench_viewer PRIVATE sightline_viewer fmt::fmt sightline_warnings)
endif()
if(TARGET sightline_pipeline)
  # Cycle time in a cell: the acceleration model, the tour under old and new costs (docs/motion.md).
  add_executable(bench_motion bench_motion.cpp)
  target_compile_definitions(bench_motion PRIVATE SIGHTLINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(bench_motion PRIVATE sightline_pipeline sightline_warnings)
endif()
