sightline_add_stage(pipeline SOURCES part.cpp plan.cpp document.cpp
                    PUBLIC_DEPS sightline_planner sightline_io sightline_mesh sightline_sampling
                                sightline_sensor sightline_raycast sightline_visibility sightline_robot
                    PRIVATE_DEPS sightline_cad nlohmann_json::nlohmann_json fmt::fmt)
target_compile_definitions(sightline_pipeline PRIVATE SIGHTLINE_VERSION="${PROJECT_VERSION}"
                                                      SIGHTLINE_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
