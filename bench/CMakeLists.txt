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
