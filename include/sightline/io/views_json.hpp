// Reading and writing lists of scanner poses as JSON:
//   {"views": [{"position": [x, y, z], "orientation": [qx, qy, qz, qw]}, ...]}
// metres, T_part_scanner (the scanner frame in the part frame). Extra keys are ignored.
#pragma once

#include <filesystem>
#include <vector>

#include "sightline/core/geometry.hpp"

namespace sightline::io {

/// Throws Error "FILE: problem" for a missing file, bad JSON, a missing or ill-typed field, a
/// non-finite number or a quaternion that is not close to unit length (|q| outside [0.9, 1.1]).
std::vector<Pose> read_views_json(const std::filesystem::path& path);
void write_views_json(const std::filesystem::path& path, const std::vector<Pose>& views);

}  // namespace sightline::io
