sightline_add_test(test_viewer SOURCES test_viewer.cpp
                   DEPS sightline_viewer sightline_pipeline sightline_mesh nlohmann_json::nlohmann_json)
target_compile_definitions(test_viewer PRIVATE SIGHTLINE_CLI="$<TARGET_FILE:sightline>")
add_dependencies(test_viewer sightline)
# A real browser (Debian chromium, headless, SwiftShader GL): fails when chromium is missing.
sightline_add_test(test_viewer_browser SOURCES test_viewer_browser.cpp
                   DEPS sightline_viewer sightline_check sightline_scan sightline_pipeline
                        sightline_mesh nlohmann_json::nlohmann_json
                        PkgConfig::STB)
