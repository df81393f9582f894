// The only translation unit including Open3D (large: keep its headers and link here). ICP is
// Open3D's point-to-plane Gauss-Newton step (TransformationEstimationPointToPlane) and its
// k-d tree; the correspondences are chosen here, because Open3D's RegistrationICP takes the
// nearest target point whatever its normal: across an edge or a thin wall it pairs a point with
// the wrong face and biases the pose (0.28 mm on a box view). Here a pair needs normals within
// 60 deg when the scan has normals. Every stage runs its full iteration count unless the update
// vanishes (Open3D's own test watches the point-to-point RMSE, which the 1 mm target spacing
// dominates, and stops while the pose still slides).
#include <open3d/geometry/KDTreeFlann.h>
#include <open3d/geometry/PointCloud.h>
#include <open3d/pipelines/registration/TransformationEstimation.h>

#include <cmath>
#include <cstdint>
#include <unordered_set>

#include "check/icp.hpp"
#include "sightline/core/parallel.hpp"

namespace sightline::check_detail {

namespace reg = open3d::pipelines::registration;

struct IcpTarget::Impl {
  open3d::geometry::PointCloud cloud;
  open3d::geometry::KDTreeFlann tree;
};

IcpTarget::IcpTarget(std::span<const Vec3> points, std::span<const Vec3> normals)
    : impl_(std::make_unique<Impl>()) {
  impl_->cloud.points_.assign(points.begin(), points.end());
  impl_->cloud.normals_.assign(normals.begin(), normals.end());
  impl_->tree.SetGeometry(impl_->cloud);
}

IcpTarget::~IcpTarget() = default;

IcpOutcome IcpTarget::align(std::span<const Vec3> source, std::span<const Vec3> normals,
                            const Pose& initial, std::span<const IcpStep> schedule, double voxel,
                            int threads) const {
  open3d::geometry::PointCloud src;
  src.points_.assign(source.begin(), source.end());
  const bool with_normals = normals.size() == source.size();
  if (with_normals) src.normals_.assign(normals.begin(), normals.end());
  // One point per voxel, the first in the cloud's order: not Open3D's VoxelDownSample, whose
  // averages across an edge lie off both faces (a 20 um bias on a box).
  open3d::geometry::PointCloud picked;
  const open3d::geometry::PointCloud* use = &src;
  if (voxel > 0) {
    std::unordered_set<std::uint64_t> seen;
    seen.reserve(source.size() / 4);
    for (std::size_t i = 0; i < source.size(); ++i) {
      const Eigen::Vector3d q = (source[i] / voxel).array().floor();
      const std::uint64_t key = (std::uint64_t(std::int64_t(q.x()) & 0x1fffff) << 42) |
                                (std::uint64_t(std::int64_t(q.y()) & 0x1fffff) << 21) |
                                std::uint64_t(std::int64_t(q.z()) & 0x1fffff);
      if (!seen.insert(key).second) continue;
      picked.points_.push_back(source[i]);
      if (with_normals) picked.normals_.push_back(normals[i]);
    }
    use = &picked;
  }
  const std::size_t n = use->points_.size();
  IcpOutcome out;
  out.source_points = n;
  Iso3 t = initial.isometry();
  open3d::geometry::PointCloud moved;
  moved.points_.resize(n);
  std::vector<int> match(n);
  const reg::TransformationEstimationPointToPlane estimation;
  reg::CorrespondenceSet corres;
  auto correspond = [&](double max_distance) {
    const Mat3 R = t.linear();
    const Vec3 p0 = t.translation();
    const double d2max = max_distance * max_distance;
    parallel_for(
        n, threads,
        [&](std::size_t a, std::size_t b) {
          std::vector<int> idx;
          std::vector<double> d2;
          for (std::size_t i = a; i < b; ++i) {
            const Vec3 p = R * use->points_[i] + p0;
            moved.points_[i] = p;
            match[i] = -1;
            if (impl_->tree.SearchKNN(p, 8, idx, d2) <= 0) continue;
            const Vec3 ni = with_normals ? Vec3(R * use->normals_[i]) : Vec3::Zero();
            for (std::size_t k = 0; k < idx.size(); ++k) {
              if (d2[k] > d2max) break;
              if (with_normals && impl_->cloud.normals_[std::size_t(idx[k])].dot(ni) < 0.5)
                continue;
              match[i] = idx[k];
              break;
            }
          }
        },
        256);
    corres.clear();
    for (std::size_t i = 0; i < n; ++i)
      if (match[i] >= 0) corres.emplace_back(int(i), match[i]);
  };
  for (const IcpStep& step : schedule) {
    for (int it = 0; it < step.iterations; ++it) {
      correspond(step.max_distance);
      if (corres.size() < 6) break;
      Iso3 update = Iso3::Identity();
      update.matrix() = estimation.ComputeTransformation(moved, impl_->cloud, corres);
      t = update * t;
      if (update.translation().norm() < 1e-10 && Eigen::AngleAxisd(update.linear()).angle() < 1e-10)
        break;
    }
  }
  correspond(schedule.empty() ? 0.0 : schedule.back().max_distance);
  double sum2 = 0;
  for (const auto& c : corres) {
    const Vec3& q = impl_->cloud.points_[std::size_t(c[1])];
    const double d =
        impl_->cloud.normals_[std::size_t(c[1])].dot(moved.points_[std::size_t(c[0])] - q);
    sum2 += d * d;
  }
  out.fitness = n ? double(corres.size()) / double(n) : 0.0;
  out.rmse = corres.empty() ? 0.0 : std::sqrt(sum2 / double(corres.size()));
  out.transform = Pose(t);
  return out;
}

}  // namespace sightline::check_detail
