sightline_add_test(test_core SOURCES test_core.cpp DEPS sightline_core sightline_io)
