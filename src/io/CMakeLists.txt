sightline_add_stage(io SOURCES atomic_file.cpp views_json.cpp points_ply.cpp robot_programs.cpp
                    controller_programs.cpp ros_export.cpp scan_ply.cpp PUBLIC_DEPS sightline_core
                    PRIVATE_DEPS nlohmann_json::nlohmann_json)
