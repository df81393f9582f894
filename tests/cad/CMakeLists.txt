sightline_add_test(test_cad SOURCES test_cad.cpp DEPS sightline_cad sightline_mesh)
sightline_add_test(test_cad_pipeline SOURCES test_cad_pipeline.cpp
                   DEPS sightline_cad sightline_pipeline sightline_viewer sightline_mesh
                        nlohmann_json::nlohmann_json)
sightline_add_test(test_cad_cli SOURCES test_cad_cli.cpp DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(test_cad_cli PRIVATE SIGHTLINE_CLI="$<TARGET_FILE:sightline>")
add_dependencies(test_cad_cli sightline)
