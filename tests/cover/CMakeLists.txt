sightline_add_test(test_cover SOURCES test_cover.cpp DEPS sightline_cover)
