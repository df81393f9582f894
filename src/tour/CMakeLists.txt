sightline_add_stage(tour SOURCES tour.cpp held_karp.cpp vns.cpp
                    PUBLIC_DEPS sightline_core PRIVATE_DEPS TBB::tbb)
