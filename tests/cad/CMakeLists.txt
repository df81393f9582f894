sightline_add_test(test_cad SOURCES test_cad.cpp DEPS sightline_cad sightline_mesh)
