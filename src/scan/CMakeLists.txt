# The virtual scanner (docs/scan.md): point clouds of planned views, with the sensor's noise.
sightline_add_stage(scan SOURCES virtual_scan.cpp scan_plan.cpp
                    PUBLIC_DEPS sightline_viewer sightline_pipeline sightline_raycast
                                sightline_sensor sightline_mesh sightline_core
                    PRIVATE_DEPS sightline_io nlohmann_json::nlohmann_json fmt::fmt)
