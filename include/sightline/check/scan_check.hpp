// The scan check (docs/scan.md): scans registered to the part (point-to-plane ICP per view from
// the plan's poses or identity, then all views together), and what they measured: coverage (a
// surface point counts when a scan point lies within the tolerance, the paper's min_NN
// criterion), the overlap of consecutive views, the scan-to-part deviation, and the unmeasured
// surface as connected regions. Works the same for the virtual scanner's clouds and a real
// scanner's.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "sightline/pipeline/part.hpp"

namespace sightline {

struct CheckOptions {
  double tolerance = 0;  ///< m: a surface point is measured when a scan point lies this close;
                         ///< 0 = the part's delta_max
  /// m: correspondence distances of the ICP schedule, coarse to fine (the first must exceed the
  /// pose error). Empty = {20, 10, 5, 2} x delta_max.
  std::vector<double> icp_distances;
  int icp_iterations = 20;  ///< per stage of the schedule
  double voxel = 0;         ///< m: ICP source voxel downsampling; 0 = delta_max
  /// Converged: at least this fraction of the view's points lie within the tolerance of the
  /// part after ICP ...
  double min_fitness = 0.5;
  double max_rmse = 0;  ///< ... with a point-to-plane RMS at most this (m; 0 = tolerance / 4)
  /// A scan point with a normal measures a surface point only when their normals are within
  /// this angle (rad, 60 deg): no counting through thin walls or across edges. Clouds without
  /// normals skip the test.
  double normal_angle = 1.0471975511965976;
  /// A surface point counts only when the scan points within the tolerance are not all to one
  /// side of it (inside the scanned patch, not beside its rim); false = the plain min_NN count,
  /// which also counts a rim of width `tolerance` around every patch.
  bool rim_test = true;
  bool align = true;  ///< false: report the scans where they are (no ICP)
  int threads = 0;    ///< 0 = all; never changes the result
  const CancelToken* cancel = nullptr;
  [[nodiscard]] std::string validate() const;
};

/// One view's scan: its points in its own frame and the pose to start from.
struct ViewCloud {
  std::vector<Vec3> points;
  std::vector<Vec3> normals;  ///< empty, or one per point (same frame)
  Pose initial;               ///< T_part_cloud to start from (the planned pose, or identity)
  std::string source;         ///< the file (for messages)
  int view = 0;               ///< the view index it stands for
};

struct ViewAlignment {
  int view = 0;
  std::string source;
  std::size_t points = 0;      ///< in the scan
  std::size_t icp_points = 0;  ///< after downsampling
  Pose initial, aligned;       ///< T_part_cloud
  double correction_m = 0;     ///< |translation| of aligned * initial^-1 (in the part frame)
  double correction_deg = 0;   ///< its rotation angle
  double fitness = 0, rmse = 0;
  bool converged = false;
  std::string problem;  ///< why it did not converge ("" when it did)
};

struct Deviation {
  std::size_t points = 0;  ///< scan points with a surface point within the tolerance
  std::size_t far = 0;     ///< scan points with none (outliers, unaligned, not the part)
  double mean = 0, rms = 0, p95 = 0, max = 0;  ///< m; signed mean, |d| for the others
};

struct UnmeasuredRegion {
  std::size_t points = 0;
  double area = 0;  ///< m^2 (points x the part's area per surface point)
  Vec3 centroid = Vec3::Zero();
  Vec3 normal = Vec3::Zero();          ///< mean of the points' normals, normalised
  std::vector<std::uint32_t> indices;  ///< surface point indices
};

struct CheckResult {
  double tolerance = 0;
  std::vector<ViewAlignment> views;
  Pose joint_correction;  ///< of the merged cloud after the per-view ICP (the part's placement)
  double joint_fitness = 0;
  bool aligned = false;                ///< every view converged
  std::vector<std::uint8_t> measured;  ///< per surface point, after alignment
  double coverage = 0;                 ///< fraction of surface points measured (after alignment)
  double coverage_before = 0;          ///< with the starting poses
  double coverage_min_nn = 0;          ///< after alignment, plain min_NN (no rim test)
  std::vector<std::size_t> view_measured;  ///< per view: surface points it measures
  std::vector<double> overlaps;  ///< view k and k+1: shared measured points / the smaller view's
  Deviation deviation;           ///< after alignment
  std::vector<UnmeasuredRegion> regions;  ///< largest first
  double seconds = 0, icp_seconds = 0;
};

/// Aligns and measures. Views that do not converge are reported and left out of the metrics.
/// Throws Error when the options are invalid or a cloud is empty.
[[nodiscard]] CheckResult check_scans(const Part& part, std::span<const ViewCloud> clouds,
                                      const CheckOptions& options);

/// Reads scan PLY files (io/scan_ply.hpp) into view clouds: a file with a `view` property is
/// split by it, one without stands for the view of its position in the list. Clouds in the
/// scanner frame start from `planned[view]` (the plan's selected views, tour order; required),
/// the others from identity. Throws Error "FILE: problem" for an empty cloud, a view index the
/// plan does not have, or a scanner-frame cloud without a plan.
[[nodiscard]] std::vector<ViewCloud> read_view_clouds(
    std::span<const std::string> files, const std::optional<std::vector<Pose>>& planned);

}  // namespace sightline
