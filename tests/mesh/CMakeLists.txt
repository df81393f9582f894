sightline_add_test(test_mesh SOURCES test_mesh.cpp DEPS sightline_mesh)
sightline_add_test(test_shapes SOURCES test_shapes.cpp DEPS sightline_mesh)
sightline_add_test(test_mesh_io SOURCES test_mesh_io.cpp DEPS sightline_mesh)
sightline_add_test(test_face_ids SOURCES test_face_ids.cpp DEPS sightline_mesh)
