sightline_add_test(test_scan SOURCES test_virtual_scan.cpp test_scan_ply.cpp
                   DEPS sightline_scan sightline_io sightline_mesh sightline_raycast)
