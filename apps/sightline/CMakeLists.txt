add_executable(sightline main.cpp)
target_link_libraries(sightline PRIVATE sightline_core sightline_io CLI11::CLI11 nlohmann_json::nlohmann_json
                                        sightline_warnings)
target_compile_definitions(sightline PRIVATE SIGHTLINE_VERSION="${PROJECT_VERSION}")
