sightline_add_test(test_check SOURCES test_check.cpp
                   DEPS sightline_check sightline_scan sightline_pipeline sightline_io sightline_mesh)
sightline_add_test(test_check_cli SOURCES test_check_cli.cpp DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(test_check_cli PRIVATE SIGHTLINE_CLI="$<TARGET_FILE:sightline>")
add_dependencies(test_check_cli sightline)
