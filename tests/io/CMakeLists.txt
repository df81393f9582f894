sightline_add_test(test_robot_programs SOURCES test_robot_programs.cpp DEPS sightline_io)
sightline_add_test(test_controller_programs SOURCES test_controller_programs.cpp DEPS sightline_io
                   sightline_robot)
