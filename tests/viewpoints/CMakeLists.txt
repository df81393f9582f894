sightline_add_test(test_viewpoints SOURCES test_sparse_visibility.cpp
                   DEPS sightline_viewpoints sightline_mesh sightline_sampling sightline_raycast)
