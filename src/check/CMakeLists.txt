# The scan check (docs/scan.md). Open3D (ICP) is linked PRIVATE and included by icp_open3d.cpp
# only.
sightline_add_stage(check SOURCES scan_check.cpp check_run.cpp icp_open3d.cpp
                    PUBLIC_DEPS sightline_viewer sightline_pipeline sightline_core
                    PRIVATE_DEPS sightline_io Open3D::Open3D nlohmann_json::nlohmann_json fmt::fmt)
