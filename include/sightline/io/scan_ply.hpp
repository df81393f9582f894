// Scanned point clouds as PLY (docs/scan.md): binary little-endian vertices x y z nx ny nz
// (float), view (int) and camera (uchar), with the frame in a header comment
// ("comment frame scanner" or "comment frame part"). The reader also takes other scanners' PLY
// clouds: ascii or binary (either byte order), any numeric property types, normals and view
// optional.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "sightline/core/geometry.hpp"

namespace sightline::io {

struct ScanCloud {
  std::vector<Vec3> points;
  std::vector<Vec3> normals;          ///< empty when the file has none
  std::vector<std::int32_t> views;    ///< empty when the file has no `view` property
  std::vector<std::uint8_t> cameras;  ///< empty when the file has no `camera` property
  std::string frame;                  ///< "scanner", "part" or "" (not said)
};

/// Writes the cloud atomically (normals, views and cameras must be empty or of the points' size;
/// missing ones are written as 0). Throws Error naming the file.
void write_scan_ply(const std::filesystem::path& path, const ScanCloud& cloud);

/// Reads a PLY point cloud. Throws Error "FILE: problem" (one line) for a missing, truncated or
/// malformed file, a file without x/y/z, or a non-finite coordinate (naming the vertex).
[[nodiscard]] ScanCloud read_scan_ply(const std::filesystem::path& path);

}  // namespace sightline::io
