sightline_add_test(test_viewpoints SOURCES test_sparse_visibility.cpp test_refinement.cpp
                   DEPS sightline_viewpoints sightline_cover sightline_mesh sightline_sampling
                        sightline_raycast)
