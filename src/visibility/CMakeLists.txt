sightline_add_stage(visibility SOURCES visibility_matrix.cpp simulation.cpp
                    PUBLIC_DEPS sightline_core sightline_sensor sightline_raycast sightline_sampling
                    PRIVATE_DEPS TBB::tbb)
