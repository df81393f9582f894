sightline_add_stage(mesh SOURCES mesh.cpp shapes.cpp mesh_io.cpp ply_reader.cpp obj_reader.cpp stl_reader.cpp
  off_reader.cpp assimp_reader.cpp PUBLIC_DEPS sightline_core PRIVATE_DEPS sightline_io assimp::assimp)
