sightline_add_stage(io SOURCES atomic_file.cpp PUBLIC_DEPS sightline_core)
