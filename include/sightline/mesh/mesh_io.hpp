// Reading meshes from files: PLY (ASCII/binary, triangle strips too), OBJ, STL (ASCII/binary),
// OFF. Cleaning and statistics. Every failure throws sightline::Error "FILE: problem".
#pragma once

#include <filesystem>
#include <string>
#include <vector>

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
  std::size_t input_triangles = 0;      ///< as read from the file (after strip expansion)
  std::size_t short_faces_dropped = 0;  ///< faces of the file with 0-2 vertices (not triangles)
  std::size_t degenerate_dropped = 0;   ///< zero-area or repeated-index triangles removed
  std::size_t duplicates_dropped = 0;   ///< triangles with the same vertex set as an earlier one
  std::size_t boundary_edges = 0;       ///< edges used by one triangle
  std::size_t non_manifold_edges = 0;   ///< edges used by three or more triangles
  std::size_t components = 0;           ///< edge-connected components
  std::size_t inconsistent_edges = 0;   ///< manifold edges whose two triangles disagree in winding
  std::size_t flipped_triangles = 0;    ///< triangles re-oriented by `orient`
  double area = 0.0;                    ///< m^2
  BoundingBox bounds;                   ///< m, after units/fit
  double scale_applied = 1.0;           ///< file units -> metres, including fit
  std::string format;                   ///< "ply", "obj", "stl", "off", else the extension
  std::string reader;                   ///< "assimp" or "sightline"
};

struct MeshLoadResult {
  TriangleMesh mesh;
  MeshStatistics stats;
};

/// Reads a mesh by its extension (case-insensitive): .ply .obj .stl .off with the project's own
/// readers (stats.reader "sightline"), any other extension assimp knows (.glb .gltf .dae .3ds
/// .fbx ...) with assimp ("assimp"). Then checks, cleans (clean_mesh, in file units), scales by
/// the units and fits. Throws Error "FILE: problem" for a missing, empty, truncated or malformed
/// file, an unknown extension, a non-finite coordinate ("vertex I", 0-based), a face index out of
/// range ("face F has index I", F 0-based; OBJ messages add the line and quote the index as
/// written), invalid options, or no triangles left after cleaning. Counts in headers are checked
/// against the file size before anything is allocated.
MeshLoadResult load_mesh(const std::filesystem::path& path, const MeshLoadOptions& options = {});

/// The same checks, cleaning, scaling and statistics for a mesh in memory (stats.format
/// "memory"); `name` stands for the file in messages ("NAME: problem").
MeshLoadResult load_mesh(const TriangleMesh& mesh, const MeshLoadOptions& options,
                         const std::string& name);

/// Cleaning on an in-memory mesh (what load_mesh does after reading): merges exactly coincident
/// vertices (the lowest index represents them), drops degenerate triangles (repeated index after
/// merging, or |cross| <= 1e-14 * longest edge^2), duplicate triangles (the same vertex set as an
/// earlier one, any order or winding; the first stays) and unreferenced vertices, keeping the
/// input order otherwise; computes topology statistics. With `orient`: per patch of triangles
/// connected by manifold edges (BFS from its lowest-index triangle), neighbours are flipped to
/// agree, and the patch keeps the orientation of the majority of its input triangles; a closed
/// component (no boundary or non-manifold edge) is then flipped as a whole if its signed volume is
/// negative, so its normals point outward. Open components have no inside and keep their majority
/// orientation. `stats` gets the counts; the result may have zero triangles (load_mesh treats that
/// as an error). Face ids (TriangleMesh::face_ids) travel with the triangles kept. Throws Error if
/// `mesh` fails validate().
TriangleMesh clean_mesh(const TriangleMesh& mesh, bool orient, MeshStatistics& stats);

/// What a user should know about a loaded mesh before trusting a plan of it, one line each without
/// the file name: inconsistent winding (wrong normals; `orient` repairs it), faces with fewer than
/// 3 vertices dropped. Empty when there is nothing to say. Every command that loads a mesh
/// reports these (the CLI on stderr, the plan document under input.warnings).
[[nodiscard]] std::vector<std::string> mesh_warnings(const MeshStatistics& stats, bool orient);

/// Writes a mesh as binary PLY (atomically).
void save_mesh_ply(const std::filesystem::path& path, const TriangleMesh& mesh);

}  // namespace sightline
