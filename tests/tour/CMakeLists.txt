sightline_add_test(test_tour SOURCES test_tour.cpp DEPS sightline_tour)
