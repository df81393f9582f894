// Points with normals as a binary little-endian PLY point cloud (x y z nx ny nz, float). The io
// stage sits below sampling, so it takes the arrays, not SurfacePoints.
#pragma once

#include <filesystem>
#include <span>

#include "sightline/core/geometry.hpp"

namespace sightline::io {

/// Writes positions[i] with normals[i] (same sizes, else Error) atomically.
void write_points_ply(const std::filesystem::path& path, std::span<const Vec3> positions,
                      std::span<const Vec3> normals);

}  // namespace sightline::io
