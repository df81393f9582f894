// Sparse visibility (SPEC 7, paper II-B2, Algorithm 4): cheap candidate viewpoints, each with an
// extrapolated visibility of a random subset P_sp of the surface points.
//
// 1. P_sp = a random fraction kappa of P.
// 2. Point visibility sampling: for each p in P_sp, candidate scanner origins on a spherical grid
//    in p's normal frame at the middle of the depth of field (rings of polar angle i*Delta_d/r_mid
//    below theta_max, about Delta_d apart along each ring, a seeded twist per point); an axis
//    k_p = r - p is kept when the ray from r to p is free and the resolution test passes.
// 3. Hierarchical binning by 5 integers: position cell (size Delta_d) and the latitude/longitude of
//    k_p (bins of Delta_beta); sorted, each run of equal keys is one orientation bin.
// 4. One centroid per orientation bin (mean origin, normalised mean axis) inheriting the points of
//    its bin: A'_sp (|P_sp| x #centroids), columns grouped in blocks by position bin.
// 5. A_sp = A'_sp x A_cams, A_cams[i][j] = (k_i . k_j > cos Delta_beta) inside each position bin.
// 6. Each centroid becomes a viewpoint: origin r_C, optical axis -k_C, a seeded random roll.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sightline/core/cancel.hpp"
#include "sightline/raycast/ray_caster.hpp"
#include "sightline/sampling/surface_points.hpp"
#include "sightline/sensor/scanner.hpp"
#include "sightline/visibility/visibility_matrix.hpp"

namespace sightline {

struct SparseVisibilityOptions {
  double kappa = 0.25;      ///< fraction of P kept in P_sp, (0, 1]
  double delta_d = 0.0;     ///< m, spatial grid spacing; 0 = eq. (3) from the scanner frustum
  double delta_beta = 0.0;  ///< rad, orientation bin size; 0 = min(fov_x, fov_y) / 4
  bool extrapolate = true;  ///< apply step 5 (A_sp = A'_sp x A_cams); false: A_sp = A'_sp
  std::uint64_t seed = 1;
  int threads = 0;                      ///< 0 = all; the result does not depend on it
  const CancelToken* cancel = nullptr;  ///< polled per batch of rays (throws Cancelled)
  [[nodiscard]] std::string validate() const;
};

struct SparseVisibilityStats {
  std::size_t sparse_points = 0;  ///< |P_sp|
  std::size_t axes_sampled = 0;   ///< candidate origins generated
  std::size_t axes_kept = 0;      ///< passing line of sight and resolution
  std::size_t position_bins = 0;
  std::size_t centroids = 0;         ///< orientation bins = candidate viewpoints
  std::size_t binned_nnz = 0;        ///< nnz of A'_sp
  std::size_t extrapolated_nnz = 0;  ///< nnz of A_sp
  double delta_d = 0.0;              ///< m, as used
  double delta_beta = 0.0;           ///< rad, as used
  double seconds = 0.0;
};

struct SparseVisibility {
  std::vector<std::uint32_t> sparse_points;  ///< indices into P of P_sp (row i of A_sp)
  std::vector<Pose> viewpoints;              ///< one per centroid (column), T_part_scanner
  VisibilityMatrix binned;                   ///< A'_sp
  VisibilityMatrix extrapolated;             ///< A_sp
  std::vector<std::size_t>
      block_ptr;  ///< columns of position bin b: [block_ptr[b], block_ptr[b+1])
  SparseVisibilityStats stats;
};

/// Spatial spacing of eq. (3): (1/3)((z_f + z_n)/2 (tan phi_x + tan phi_y) + z_f - z_n).
double default_delta_d(const Frustum& frustum);
/// min(phi_x, phi_y) / 4.
double default_delta_beta(const Frustum& frustum);

/// Step 2-3 key of an axis (exposed for tests): position cell of `origin` at spacing delta_d and
/// latitude/longitude bins of the unit direction `axis` at delta_beta.
struct AxisKey {
  std::int32_t px, py, pz, lat, lon;
  friend auto operator<=>(const AxisKey&, const AxisKey&) = default;
};
AxisKey axis_key(const Vec3& origin, const Vec3& axis, double delta_d, double delta_beta);

SparseVisibility build_sparse_visibility(const SurfacePoints& points, const RayCaster& caster,
                                         const ScannerModel& scanner, const MeasurementSpec& spec,
                                         const SparseVisibilityOptions& options);

}  // namespace sightline
