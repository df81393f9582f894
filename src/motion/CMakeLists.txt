sightline_add_stage(motion SOURCES path_validation.cpp ompl_planner.cpp cycle_time.cpp
                    PUBLIC_DEPS sightline_core PRIVATE_DEPS ${OMPL_LIBRARIES})
target_include_directories(sightline_motion SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
