// Reading meshes from files: PLY (ASCII/binary, triangle strips too), OBJ, STL (ASCII/binary),
// OFF. Cleaning and statistics. Every failure throws sightline::Error "FILE: problem".
#pragma once

#include <filesystem>
#include <string>

#include "sightline/mesh/mesh.hpp"

namespace sightline {

enum class InputUnits { kMillimetre, kMetre };

struct MeshLoadOptions {
  InputUnits units = InputUnits::kMillimetre;  ///< unit of the file's coordinates
  double fit_length = 0.0;  ///< metres; > 0: scale uniformly so the longest bbox side is this,
                            ///< centred at the origin (the benchmark convention). 0: keep.
  bool orient = false;      ///< repair inconsistent winding (per connected component)
  [[nodiscard]] std::string validate() const;  ///< empty when valid
};

/// What was found and done while loading; all counts refer to the cleaned mesh unless noted.
struct MeshStatistics {
  std::size_t vertices = 0;
  std::size_t triangles = 0;
  std::size_t input_triangles = 0;       ///< as read from the file (after strip expansion)
  std::size_t degenerate_dropped = 0;    ///< zero-area or repeated-index triangles removed
  std::size_t duplicates_dropped = 0;    ///< triangles with the same vertex set as an earlier one
  std::size_t boundary_edges = 0;        ///< edges used by one triangle
  std::size_t non_manifold_edges = 0;    ///< edges used by three or more triangles
  std::size_t components = 0;            ///< edge-connected components
  std::size_t inconsistent_edges = 0;    ///< manifold edges whose two triangles disagree in winding
  std::size_t flipped_triangles = 0;     ///< triangles re-oriented by `orient`
  double area = 0.0;                     ///< m^2
  BoundingBox bounds;                    ///< m, after units/fit
  double scale_applied = 1.0;            ///< file units -> metres, including fit
  std::string format;                    ///< "ply", "obj", "stl", "off"
  std::string reader;                    ///< "assimp" or "sightline"
};

struct MeshLoadResult {
  TriangleMesh mesh;
  MeshStatistics stats;
};

MeshLoadResult load_mesh(const std::filesystem::path& path, const MeshLoadOptions& options = {});

/// Cleaning on an in-memory mesh (what load_mesh does after reading): drops degenerate and
/// duplicate triangles and unreferenced vertices, merges exactly coincident vertices, computes
/// topology statistics, and re-orients when asked. `stats` gets the counts.
TriangleMesh clean_mesh(const TriangleMesh& mesh, bool orient, MeshStatistics& stats);

/// Writes a mesh as binary PLY (atomically).
void save_mesh_ply(const std::filesystem::path& path, const TriangleMesh& mesh);

}  // namespace sightline
