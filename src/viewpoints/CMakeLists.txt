sightline_add_stage(viewpoints SOURCES sparse_visibility.cpp sparse_sampling.cpp
                    PUBLIC_DEPS sightline_visibility sightline_sensor sightline_raycast sightline_sampling
                    PRIVATE_DEPS TBB::tbb)
