sightline_add_test(test_visibility_matrix SOURCES test_visibility_matrix.cpp DEPS sightline_visibility)
sightline_add_test(test_simulation SOURCES test_simulation.cpp
                   DEPS sightline_visibility sightline_sensor sightline_raycast sightline_sampling
                        sightline_mesh)
