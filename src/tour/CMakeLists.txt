sightline_add_stage(tour SOURCES tour.cpp held_karp.cpp vns.cpp local_search.cpp
                    PUBLIC_DEPS sightline_core PRIVATE_DEPS TBB::tbb)
