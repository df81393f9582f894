# The command line. CLI11 is confined to main.cpp (slow to compile).
add_executable(sightline main.cpp commands.cpp bench.cpp report.cpp plot.cpp scan_command.cpp
                         check_command.cpp batch_command.cpp)
target_link_libraries(sightline PRIVATE sightline_check sightline_scan sightline_viewer sightline_pipeline sightline_cad sightline_planner sightline_io sightline_mesh sightline_sampling
                                        sightline_sensor sightline_raycast sightline_visibility
                                        CLI11::CLI11 nlohmann_json::nlohmann_json fmt::fmt
                                        PkgConfig::STB sightline_warnings)
target_compile_definitions(sightline PRIVATE SIGHTLINE_VERSION="${PROJECT_VERSION}"
                                            SIGHTLINE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
# `sightline batch` execs the Python catalogue engine (batch_command.cpp, docs/batch.md) with the
# configured interpreter on the build's package folder (python/CMakeLists.txt puts it there).
if(Python_EXECUTABLE)
  set(SIGHTLINE_BATCH_PYTHON ${Python_EXECUTABLE})
else()
  set(SIGHTLINE_BATCH_PYTHON python3)
endif()
target_compile_definitions(sightline PRIVATE SIGHTLINE_PYTHON="${SIGHTLINE_BATCH_PYTHON}"
                                            SIGHTLINE_PYTHON_DIR="${CMAKE_BINARY_DIR}/python")
