// The virtual scanner (docs/scan.md): the point cloud a structured-light scanner would deliver at
// each view. A ray per camera pixel (the sensor's grid, optionally subsampled) finds the surface;
// a point is kept where the projector and that camera both see it under the SPEC 4 rules (the
// sensor stage's tests, the projector's line of sight by an occlusion ray; the camera's is the
// hit itself); then the sensor's noise model (ScanNoise: depth noise growing with range, dropouts
// at grazing incidence, outliers) and an optional robot pose error. Everything is seeded per view
// and per pixel, so the result does not depend on the thread count.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "sightline/core/cancel.hpp"
#include "sightline/core/geometry.hpp"
#include "sightline/mesh/mesh.hpp"
#include "sightline/raycast/ray_caster.hpp"
#include "sightline/sensor/scanner.hpp"

namespace sightline {

struct ScanOptions {
  MeasurementSpec spec;  ///< delta_max 1 mm, theta_max 70 deg (the plan's)
  int subsample = 1;     ///< every n-th pixel row and column of each camera (1 = the full grid)
  bool noise = true;     ///< apply the scanner's ScanNoise (false: exact points, no dropout)
  double pose_error_position = 0;  ///< m: each view's scanner is displaced by exactly this, in a
                                   ///< uniformly random direction (robot and calibration error)
  double pose_error_angle = 0;     ///< rad: and rotated by exactly this about a random axis
  std::uint64_t seed = 1;          ///< of the noise and the pose errors
  int threads = 0;                 ///< 0 = all; never changes the result
  const CancelToken* cancel = nullptr;         ///< polled between pixel rows (throws Cancelled)
  [[nodiscard]] std::string validate() const;  ///< empty when valid, else the problem in words
};

/// Why camera rays gave no point (counts over a view).
struct ScanCounts {
  std::size_t rays = 0;               ///< camera rays cast
  std::size_t misses = 0;             ///< no surface, or first surface outside the depth of field
  std::size_t camera_rejects = 0;     ///< the camera's incidence or resolution test failed
  std::size_t projector_rejects = 0;  ///< frustum, incidence or resolution for the projector
  std::size_t shadowed = 0;  ///< the projector's line of sight (or another camera's) blocked
  std::size_t dropouts = 0;  ///< the noise model dropped it (grazing incidence)
  std::size_t outliers = 0;  ///< kept, displaced by the outlier model
  std::size_t points = 0;    ///< kept
  ScanCounts& operator+=(const ScanCounts& o);
};

struct ViewScan {
  Pose planned;  ///< T_part_scanner as planned
  Pose actual;   ///< where the scanner really was: planned * error (= planned without error)
  std::vector<Vec3> points;           ///< scanner frame, as a real scanner delivers them
  std::vector<Vec3> normals;          ///< scanner frame: the true surface normal (unit)
  std::vector<std::uint8_t> cameras;  ///< the camera (index into ScannerModel::cameras) per point
  ScanCounts counts;
};

struct ScanResult {
  std::vector<ViewScan> views;
  ScanCounts totals;
  double seconds = 0;            ///< wall time of the scan (rays, tests, noise)
  double points_per_second = 0;  ///< totals.points / seconds
  double cpu_seconds = 0;        ///< processor time of the whole process meanwhile (all threads)
};

/// Scans `mesh` (the caster must be built from it) from each view (T_part_scanner). Throws Error
/// when the options, the scanner or a pose are invalid.
ScanResult scan_views(const TriangleMesh& mesh, const RayCaster& caster,
                      const ScannerModel& scanner, std::span<const Pose> views,
                      const ScanOptions& options);

/// The pose error of view `view`: a rigid motion moving by exactly `position` metres and rotating
/// by exactly `angle` radians, directions drawn from derive_seed(seed, view).
[[nodiscard]] Pose pose_error(std::uint64_t seed, std::size_t view, double position, double angle);

}  // namespace sightline
