// Must NOT compile against io's include roots: io does not declare the sampling stage.
#include "sightline/io/points_ply.hpp"
#include "sightline/sampling/surface_points.hpp"
