# The viewer stage: plan.json read back, its coverage recomputed, the HTML viewer and the renderer.
sightline_add_stage(viewer SOURCES plan_file.cpp check_file.cpp viewer.cpp render.cpp
                    PUBLIC_DEPS sightline_pipeline sightline_robot sightline_raycast sightline_visibility
                                sightline_mesh sightline_sensor
                    PRIVATE_DEPS sightline_io sightline_core nlohmann_json::nlohmann_json fmt::fmt
                                 PkgConfig::STB)
