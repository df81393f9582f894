sightline_add_test(test_cli SOURCES test_cli.cpp DEPS sightline_mesh nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli PRIVATE SIGHTLINE_CLI="$<TARGET_FILE:sightline>")
add_dependencies(test_cli sightline)
