sightline_add_stage(robot SOURCES kinematics.cpp robot_model.cpp cell.cpp cell_yaml.cpp collision_fcl.cpp reachability.cpp
  PUBLIC_DEPS sightline_core sightline_mesh sightline_io PRIVATE_DEPS urdfdom::urdfdom_model yaml-cpp fcl)
