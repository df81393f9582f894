sightline_add_stage(cover SOURCES greedy.cpp vns.cpp exact.cpp
                    PUBLIC_DEPS sightline_visibility PRIVATE_DEPS PkgConfig::CBC TBB::tbb sightline_core)
