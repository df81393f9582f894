sightline_add_test(test_pipeline SOURCES test_pipeline.cpp
                   DEPS sightline_pipeline sightline_mesh nlohmann_json::nlohmann_json)
