sightline_add_stage(robot SOURCES kinematics.cpp PUBLIC_DEPS sightline_core)
