sightline_add_stage(cad SOURCES cad_reader.cpp cad_solids.cpp
                    PUBLIC_DEPS sightline_mesh
                    PRIVATE_DEPS ${SIGHTLINE_OCCT_LIBRARIES} fmt::fmt)
# OpenCASCADE's headers as system headers (they warn under -Wextra with C++20).
target_include_directories(sightline_cad SYSTEM PRIVATE ${OpenCASCADE_INCLUDE_DIR})
