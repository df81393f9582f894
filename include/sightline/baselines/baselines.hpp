// The paper's baseline viewpoint generators (SPEC 9, paper I-B, Algorithms 1 and 2). Both sample
// n_cams = area / (20 delta_max^2) viewpoints from a mesh decimated with VTK's vtkDecimatePro to
// about n_cams faces. Their poses are then simulated densely like any other candidates. The exact
// potential field is documented in docs/baselines.md.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sightline/mesh/mesh.hpp"
#include "sightline/sampling/surface_points.hpp"
#include "sightline/sensor/scanner.hpp"

namespace sightline {

struct BaselineOptions {
  double views_per_area = 1.0 / 20.0;  ///< n_cams = views_per_area * area / delta_max^2
  std::size_t max_views = 20000;       ///< cap on n_cams
  std::uint64_t seed = 1;
  int threads = 0;
  [[nodiscard]] std::string validate() const {
    if (!(views_per_area > 0) || views_per_area > 1e6) return "views_per_area must be in (0, 1e6]";
    if (max_views < 1) return "max_views must be >= 1";
    return {};
  }
};

struct BaselineViews {
  std::vector<Pose> views;          ///< T_part_scanner
  std::size_t requested = 0;        ///< n_cams
  std::size_t decimated_faces = 0;  ///< faces left by vtkDecimatePro
  double decimation_seconds = 0.0;
  double sampling_seconds = 0.0;
};

/// Decimates `mesh` with vtkDecimatePro to about `target_faces` triangles (topology may change;
/// boundary vertices may be deleted), dropping degenerate output triangles.
TriangleMesh decimate_pro(const TriangleMesh& mesh, std::size_t target_faces);

/// Scott's offset DOF (Algorithm 1): a view at each decimated face's barycentre b, at
/// b + n (z_n + z_f)/2, looking along -n, with a seeded random roll.
BaselineViews offset_dof_views(const TriangleMesh& mesh, const ScannerModel& scanner,
                               const MeasurementSpec& spec, const BaselineOptions& options);

/// Jing et al.'s potential field (Algorithm 2): n_cams origins uniform in the shell of points
/// outside the part at distance [z_n, z_f] from `points`; each axis along the potential field of
/// the decimated surface (docs/baselines.md), seeded random roll.
BaselineViews potential_field_views(const TriangleMesh& mesh, const SurfacePoints& points,
                                    const ScannerModel& scanner, const MeasurementSpec& spec,
                                    const BaselineOptions& options);

}  // namespace sightline
