sightline_add_test(test_check SOURCES test_check.cpp
                   DEPS sightline_check sightline_scan sightline_pipeline sightline_io sightline_mesh)
