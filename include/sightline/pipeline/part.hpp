// A prepared part: the mesh (read, cleaned, scaled), its surface points with normals, the sensor
// and the measurement spec, the ray caster and the simulation scene, with their lifetimes tied
// inside one value. Every front end (the command line, the benchmarks, Python, the batch runner)
// prepares a part here and plans it with plan_part (plan.hpp). Design: docs/architecture.md.
#pragma once

#include <filesystem>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "sightline/core/cancel.hpp"
#include "sightline/mesh/mesh_io.hpp"
#include "sightline/sampling/surface_points.hpp"
#include "sightline/sensor/scanner.hpp"
#include "sightline/visibility/simulation.hpp"

namespace sightline {

/// Progress and cancellation of a long call. The library never prints: it hands one-line progress
/// messages to `progress` (called on the calling thread, may be empty) and polls `cancel`, throwing
/// Cancelled within about a second of cancel() (a dense simulation batch is the longest step).
struct RunControl {
  std::function<void(const std::string& message)> progress;
  /// One-line warnings ("FILE: problem"): what the user should know before trusting the result
  /// (e.g. inconsistent winding). Empty = handed to `progress` as "warning: ...".
  std::function<void(const std::string& message)> warning;
  const CancelToken* cancel = nullptr;

  void say(const std::string& message) const {
    if (progress) progress(message);
  }
  void warn(const std::string& message) const {
    if (warning) {
      warning(message);
    } else {
      say("warning: " + message);
    }
  }
};

/// How a part is prepared. Units: SI. Each setting is named in messages as the command line
/// spells it.
struct PartSettings {
  InputUnits units = InputUnits::kMillimetre;  ///< --units: of the mesh file's coordinates
  double fit_length = 0.0;  ///< --fit, m: > 0 scales so the longest bounding-box side is this,
                            ///< centred at the origin (the benchmark convention); 0 keeps the size
  bool orient = false;      ///< --orient: repair inconsistent triangle winding
  std::string sensor = "gocator3520";     ///< --sensor: a preset name or a sensor YAML file
  double delta_max = 1e-3;                ///< --delta, m: the largest allowed point spacing
  double theta_max = 1.2217304763960306;  ///< --theta-max, rad (70 deg): largest incidence angle
  double oversampling = 10;  ///< Monte Carlo samples per target point of the Poisson-disk pass
  /// Largest surface point count (area / delta^2) a part may ask for: a guard against a part in
  /// metres read as millimetres, or a delta far too fine (12 M points took 412 s and 15 GB
  /// before failing); 655 k points (the dragon at 800 mm) plan in about 13 s.
  std::size_t max_points = 5'000'000;
  std::uint64_t seed = 1;  ///< --seed of the surface sampling
  int threads = 0;         ///< --threads (0 = all); never changes the result
  /// --chordal, m: CAD tessellation (STEP/IGES), the largest distance between a facet and the
  /// exact surface at the part's final size; 0 = delta_max / 10 (0.1 mm at --delta 1mm).
  double chordal = 0;
  double angular = 0.17453292519943295;  ///< --angular, rad (10 deg): CAD tessellation's
                                         ///< largest angle between neighbouring facet normals
  /// --faces: the target faces (ids as inspect and plan.json report them); planning measures
  /// only their points, the other faces still occlude. Empty = every face.
  std::vector<std::uint32_t> faces;

  /// The chordal deviation the CAD tessellation uses (chordal, or delta_max / 10).
  [[nodiscard]] double chordal_deviation() const { return chordal > 0 ? chordal : delta_max / 10; }

  /// Empty if usable, else the problem naming the setting (e.g. "--delta must be > 0, got -1 mm").
  [[nodiscard]] std::string validate() const;
};

/// A face of the part (a CAD face, or a face id of an in-memory mesh), after cleaning and scaling.
struct PartFace {
  std::uint32_t id = 0;
  std::string surface;        ///< CAD: plane, cylinder, cone, ... ("" for a mesh's face ids)
  double area = 0;            ///< m^2: the exact CAD area (scaled), else the mesh area
  double mesh_area = 0;       ///< m^2: of its triangles
  std::size_t triangles = 0;  ///< after cleaning (0: OpenCASCADE could not tessellate it)
  std::size_t points = 0;     ///< surface points sampled on it (targets or not)
  bool target = true;         ///< in --faces (or no --faces given)
  int solid = -1;             ///< CAD: the solid it bounds, -1 none
};

/// How a CAD file was read (empty `format` for mesh files).
struct CadInput {
  std::string format;     ///< "step" or "iges"; "" = not a CAD file
  std::string file_unit;  ///< the length unit the file states
  std::size_t solids = 0, shells = 0, open_shells = 0, loose_faces = 0, sewn_faces = 0,
              dropped_faces = 0;
  double chordal = 0;  ///< m at the part's final size
  double angular = 0;  ///< rad
  double read_seconds = 0, tessellation_seconds = 0;
  std::vector<std::string> warnings;  ///< what was dropped or repaired, one line each
};

/// A part's mesh as read (mesh or CAD file), before sampling: what `inspect` reports.
struct PartMesh {
  MeshLoadResult loaded;
  CadInput cad;
  std::vector<PartFace> faces;  ///< by id; points are 0 here
};

/// Reads a mesh file, or a CAD file (.step .stp .iges .igs: tessellated by the cad stage with
/// settings.chordal_deviation() and settings.angular, units from the file, always oriented), and
/// cleans and scales it. Throws Error "FILE: problem".
[[nodiscard]] PartMesh read_part_mesh(const std::filesystem::path& file,
                                      const PartSettings& settings,
                                      const CancelToken* cancel = nullptr);

class Part {
 public:
  /// Reads the mesh or CAD file (read_part_mesh), cleans and scales it, loads the sensor, checks
  /// the spec against it, samples the surface and builds the ray caster and the scene. Throws Error
  /// "FILE: problem" (or Cancelled). The sensor is loaded first, so a bad sensor fails before any
  /// work.
  static Part load(const std::filesystem::path& mesh, const PartSettings& settings,
                   const RunControl& control = {});
  /// The same from an in-memory mesh (cleaned as a file would be; `settings.units` and
  /// `fit_length` apply); `name` stands for the file in messages and in the plan document.
  static Part from_mesh(const TriangleMesh& mesh, const PartSettings& settings,
                        const std::string& name = "mesh", const RunControl& control = {});

  Part(Part&&) noexcept;
  Part& operator=(Part&&) noexcept;
  ~Part();

  [[nodiscard]] const std::string& name() const;  ///< the mesh path, or the given name
  [[nodiscard]] const TriangleMesh& mesh() const;
  [[nodiscard]] const MeshStatistics& mesh_stats() const;
  [[nodiscard]] const SurfacePoints& points() const;
  [[nodiscard]] const SamplingResult& sampling() const;  ///< statistics (its points are moved out)
  [[nodiscard]] const ScannerModel& scanner() const;
  [[nodiscard]] const MeasurementSpec& spec() const;
  [[nodiscard]] const SimulationScene& scene() const;
  [[nodiscard]] const PartSettings& settings() const;
  /// The warnings given while preparing the part ("FILE: problem"; also handed to
  /// RunControl::warn): the mesh's (mesh_warnings) and a surface too small for its spacing.
  [[nodiscard]] const std::vector<std::string>& warnings() const;
  /// The part's faces by id (empty when the mesh has no face ids).
  [[nodiscard]] const std::vector<PartFace>& faces() const;
  /// The face of every surface point, in points() order (empty when the mesh has no face ids).
  [[nodiscard]] const std::vector<std::uint32_t>& point_faces() const;
  [[nodiscard]] const CadInput& cad() const;  ///< how the CAD file was read (format "" if not)

  /// The same part with only the surface points where keep[i] != 0 (the mesh, sensor and
  /// settings unchanged; a new caster and scene): what `plan --measured` plans on. Throws Error
  /// when keep's size differs from the number of points.
  [[nodiscard]] Part subset(std::span<const std::uint8_t> keep) const;

  /// Dense simulation of the given scanner poses (T_part_scanner) against the part's points.
  [[nodiscard]] SimulationResult simulate(std::span<const Pose> views, int threads = 0) const;

  struct Impl;

 private:
  explicit Part(std::unique_ptr<Impl> impl);
  static Part finish(std::unique_ptr<Impl> impl, const RunControl& control);
  std::unique_ptr<Impl> impl_;
};

}  // namespace sightline
