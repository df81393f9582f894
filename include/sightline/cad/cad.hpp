// CAD input (STEP, IGES) through OpenCASCADE, which stays inside this stage (linked PRIVATE): the
// B-rep is read with the units its file states, loose faces are sewn, every face is tessellated
// within a chordal and an angular deviation and keeps its identity (TriangleMesh::face_ids).
// Design and figures: docs/cad.md.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <variant>
#include <vector>

#include "sightline/core/cancel.hpp"
#include "sightline/mesh/mesh.hpp"

namespace sightline::cad {

/// True for the extensions read here: .step .stp .iges .igs (any case).
[[nodiscard]] bool is_cad_file(const std::filesystem::path& path);

struct TessellationOptions {
  /// m, at the part's final size (after fit_length): the largest distance between a facet and
  /// the exact surface. The pipeline's default is delta_max / 10 (0.1 mm at --delta 1mm).
  double chordal = 1e-4;
  /// rad (10 deg): the largest angle between the normals of neighbouring facets on a curved face
  /// (what bounds small radii, where the chordal deviation alone allows coarse facets).
  double angular = 0.17453292519943295;
  /// m: > 0 when the part will be scaled so its longest side is this (the chordal deviation is
  /// then converted to the file's scale); 0 keeps the file's size.
  double fit_length = 0;
  /// Sew faces that belong to no shell (IGES trimmed surfaces) into shells, so that neighbouring
  /// faces share their edge points and the tessellation is watertight.
  bool sew = true;
  /// Refuse a tessellation asking for more than this (part size / chordal), a guard against a
  /// chordal deviation given in the wrong unit.
  double max_size_ratio = 1e6;
  [[nodiscard]] std::string validate() const;  ///< empty when valid, else the problem in words
};

/// One face of the B-rep.
struct Face {
  std::uint32_t id = 0;       ///< 0-based, in the order of the file (the triangles' face_ids)
  std::string surface;        ///< plane, cylinder, cone, sphere, torus, bezier, bspline,
                              ///< revolution, extrusion, offset or other
  double area = 0;            ///< m^2: exact (OpenCASCADE's surface integral), at the file's size
  std::size_t triangles = 0;  ///< of its tessellation; 0 = dropped (see warnings)
  int solid = -1;             ///< 0-based index of the solid it bounds, -1 = none
};

struct CadStatistics {
  std::string format;             ///< "step" or "iges"
  std::string file_unit;          ///< the length unit the file states ("millimetre", "inch", ...)
  double metres_per_unit = 1e-3;  ///< scale from the coordinates OpenCASCADE returns to metres
  std::size_t solids = 0;
  std::size_t shells = 0;
  std::size_t open_shells = 0;  ///< shells with free edges (after sewing)
  std::size_t free_edges = 0;   ///< edges of those shells bounding one face only
  std::size_t loose_faces = 0;  ///< faces in no shell as read (before sewing)
  std::size_t sewn_faces = 0;   ///< loose faces that sewing put into a shell
  std::size_t faces = 0;
  std::size_t dropped_faces = 0;    ///< faces OpenCASCADE could not tessellate
  double chordal_file = 0;          ///< the chordal deviation used, in the file's coordinates
  double read_seconds = 0;          ///< parsing and transfer
  double tessellation_seconds = 0;  ///< sewing and meshing
};

struct CadMesh {
  TriangleMesh mesh;        ///< metres, at the file's size, face_ids set; not cleaned
  std::vector<Face> faces;  ///< by id
  CadStatistics stats;
  std::vector<std::string> warnings;  ///< what was dropped or repaired, one line each
};

/// Reads a STEP or IGES file and tessellates it. Throws Error "FILE: problem" (one line) for a
/// missing, empty or unparsable file, a file with no faces, invalid options, a tessellation that
/// would be too fine, or no face OpenCASCADE can tessellate; faces it cannot tessellate are
/// dropped with a warning, open shells are kept with a warning. Polls `cancel` between steps.
[[nodiscard]] CadMesh read_cad(const std::filesystem::path& path,
                               const TessellationOptions& options = {},
                               const CancelToken* cancel = nullptr);

// Generated solids, written by OpenCASCADE: test oracles, examples and benchmark parts. Millimetres
// (the solids' sizes are given in metres and written in the file's unit).
enum class CadFormat { kStep, kIges };

/// A box (corner at the origin) with a cylindrical bore through it along z, at the centre of the
/// xy-face: 6 planar faces (top and bottom with a hole) and the bore's cylinder.
struct BoxWithBore {
  Vec3 size{0.04, 0.03, 0.02};
  double bore_radius = 0.005;
};
/// A cylinder along z from z = 0: lateral face and two discs.
struct Cylinder {
  double radius = 0.01;
  double height = 0.03;
};
/// A box (corner at the origin) with a rectangular blind pocket sunk from the top face at its
/// centre: 6 outer faces (the top one with a rectangular hole), 4 pocket walls, the pocket floor.
struct BoxWithPocket {
  Vec3 size{0.04, 0.03, 0.02};
  Vec3 pocket{0.02, 0.01, 0.01};  ///< x, y side and depth
};
/// A plate (corner at the origin) with a grid of blind holes drilled from the top, each with a
/// cylinder wall and a flat floor: 6 + 2 * rows * cols faces (the benchmark's CAD part).
struct DrilledPlate {
  Vec3 size{0.2, 0.12, 0.02};
  int rows = 8;
  int cols = 12;
  double hole_radius = 0.004;
  double hole_depth = 0.012;
};
/// Not a solid: a box (corner at the origin) without its top face, an open shell of 5 faces.
struct OpenBox {
  Vec3 size{0.04, 0.03, 0.02};
};
/// Bad CAD, for the tests: `degenerate` planar faces that have no area (their three corners lie
/// on one line), which no tessellator can triangulate, beside a box (corner at the origin), or
/// alone with `box` false. The degenerate faces come after the box's 6 faces in the file.
struct BoxWithDegenerateFaces {
  Vec3 size{0.04, 0.03, 0.02};
  int degenerate = 2;
  bool box = true;
};
using Solid = std::variant<BoxWithBore, Cylinder, BoxWithPocket, DrilledPlate, OpenBox,
                           BoxWithDegenerateFaces>;

/// Writes the solid in `unit` ("MM", "M" or "IN": the coordinates are converted and the file
/// states the unit) atomically. IGES is written as trimmed surfaces, the common form, which has
/// no shells: reading it back needs sewing. Throws Error naming the file.
void write_solid(const Solid& solid, const std::filesystem::path& path, CadFormat format,
                 const std::string& unit = "MM");

}  // namespace sightline::cad
