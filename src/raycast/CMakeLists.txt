sightline_add_stage(raycast SOURCES embree_caster.cpp brute_force_caster.cpp ray_caster.cpp
                    PUBLIC_DEPS sightline_mesh PRIVATE_DEPS embree TBB::tbb)
