sightline_add_stage(core SOURCES geometry.cpp parallel.cpp units.cpp PRIVATE_DEPS TBB::tbb)
