// Control for the layering test: the io stage's own header compiles against io's include roots.
#include "sightline/io/points_ply.hpp"
