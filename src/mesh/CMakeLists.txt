sightline_add_stage(mesh SOURCES mesh.cpp shapes.cpp PUBLIC_DEPS sightline_core PRIVATE_DEPS sightline_io)
