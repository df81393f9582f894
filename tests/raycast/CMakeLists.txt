sightline_add_test(test_raycast SOURCES test_raycast.cpp DEPS sightline_raycast)
# The private header raycast/embree_baseline.hpp (the bench strategies, tested against the oracle).
target_include_directories(test_raycast PRIVATE ${PROJECT_SOURCE_DIR}/src)
