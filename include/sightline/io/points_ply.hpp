// Surface points with normals as a binary little-endian PLY point cloud (x y z nx ny nz, float).
#pragma once

#include <filesystem>

#include "sightline/sampling/surface_points.hpp"

namespace sightline::io {

void write_points_ply(const std::filesystem::path& path, const SurfacePoints& points);

}  // namespace sightline::io
