sightline_add_test(test_cli SOURCES test_cli.cpp DEPS sightline_mesh nlohmann_json::nlohmann_json)
target_compile_definitions(test_cli PRIVATE SIGHTLINE_CLI="$<TARGET_FILE:sightline>")
add_dependencies(test_cli sightline)

# The rejection table runs as one ctest entry (its fixture, a plan read back by view and render,
# is built once per process).
add_executable(test_cli_rejections test_cli_rejections.cpp)
target_link_libraries(test_cli_rejections PRIVATE sightline_mesh sightline_testing GTest::gtest_main
                                                  sightline_warnings)
target_compile_definitions(test_cli_rejections PRIVATE SIGHTLINE_CLI="$<TARGET_FILE:sightline>")
add_dependencies(test_cli_rejections sightline)
add_test(NAME Cli.RejectionTable COMMAND test_cli_rejections)
set_tests_properties(Cli.RejectionTable PROPERTIES TIMEOUT 900)
