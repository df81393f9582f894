sightline_add_stage(cover SOURCES greedy.cpp vns.cpp exact.cpp branch_bound.cpp bit_problem.cpp
                    PUBLIC_DEPS sightline_visibility PRIVATE_DEPS PkgConfig::CBC TBB::tbb sightline_core)
