sightline_add_test(test_cad SOURCES test_cad.cpp DEPS sightline_cad sightline_mesh)
sightline_add_test(test_cad_pipeline SOURCES test_cad_pipeline.cpp
                   DEPS sightline_cad sightline_pipeline sightline_viewer sightline_mesh
                        nlohmann_json::nlohmann_json)
