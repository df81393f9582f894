#include "sightline/core/geometry.hpp"

#include <cmath>

namespace sightline {

Pose pose_looking_along(const Vec3& origin, const Vec3& axis, double roll) {
  const Vec3 z = axis.normalized();
  // Pick the world axis least aligned with z as the helper for x (deterministic, no flips).
  Vec3 helper = Vec3::UnitX();
  if (std::abs(z.x()) > std::abs(z.y()) || std::abs(z.x()) > std::abs(z.z())) {
    helper = std::abs(z.y()) < std::abs(z.z()) ? Vec3::UnitY() : Vec3::UnitZ();
  }
  Vec3 x = (helper - helper.dot(z) * z).normalized();
  Vec3 y = z.cross(x);
  Mat3 r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = z;
  const Quat q = Quat(r) * Quat(Eigen::AngleAxisd(roll, Vec3::UnitZ()));
  return Pose(origin, q);
}

}  // namespace sightline
