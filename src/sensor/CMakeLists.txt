sightline_add_stage(sensor SOURCES scanner.cpp scanner_yaml.cpp
                    PUBLIC_DEPS sightline_core PRIVATE_DEPS yaml-cpp)
