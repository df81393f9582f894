// Stage-local seam over Open3D's point-to-plane ICP (icp_open3d.cpp is the one translation unit
// that includes Open3D; docs/scan.md says why Open3D).
#pragma once

#include <memory>
#include <span>
#include <vector>

#include "sightline/core/geometry.hpp"

namespace sightline::check_detail {

struct IcpStep {
  double max_distance = 0;  ///< m, correspondence distance of this stage of the schedule
  int iterations = 30;
};

struct IcpOutcome {
  Pose transform;                 ///< T_part_cloud after ICP
  double fitness = 0;             ///< fraction of source points paired within the last distance
  double rmse = 0;                ///< m, point-to-plane RMS of those pairs
  std::size_t source_points = 0;  ///< after voxel downsampling
};

/// The target: the part's surface points and their normals, kept as an Open3D cloud.
class IcpTarget {
 public:
  IcpTarget(std::span<const Vec3> points, std::span<const Vec3> normals);
  ~IcpTarget();
  IcpTarget(const IcpTarget&) = delete;
  IcpTarget& operator=(const IcpTarget&) = delete;
  /// Aligns `source` (its own frame; `normals` empty or one per point) to the target from
  /// `initial`, through the schedule (coarse to fine), the source voxel-downsampled at `voxel` m
  /// (0 = no downsampling). The result does not depend on `threads`.
  [[nodiscard]] IcpOutcome align(std::span<const Vec3> source, std::span<const Vec3> normals,
                                 const Pose& initial, std::span<const IcpStep> schedule,
                                 double voxel, int threads) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace sightline::check_detail
