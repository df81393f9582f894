// Geometric vocabulary shared by every stage. Eigen is the project's linear-algebra vocabulary
// (value types, header-only), as in opw_kinematics; no other third-party type appears in a public
// header. Units: metres and radians throughout (SPEC 2).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace sightline {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;
using Iso3 = Eigen::Isometry3d;
/// Joint values of a robot or a cell, one per axis (rad, or m for a linear axis): the one joint
/// vector type of the robot, motion and io stages (the tour works on Eigen vectors of the same
/// values, converted where the cell plan builds its tour problem).
using JointVector = std::vector<double>;

/// A rigid transform T_a_b (frame b expressed in frame a): position of b's origin in a, and the
/// unit quaternion rotating b's axes into a. Default: identity.
struct Pose {
  Vec3 position = Vec3::Zero();
  Quat orientation = Quat::Identity();

  Pose() = default;
  Pose(const Vec3& p, const Quat& q) : position(p), orientation(q.normalized()) {}
  explicit Pose(const Iso3& t)
      : position(t.translation()), orientation(Quat(t.linear()).normalized()) {}

  [[nodiscard]] Mat3 rotation() const { return orientation.toRotationMatrix(); }
  [[nodiscard]] Iso3 isometry() const {
    Iso3 t = Iso3::Identity();
    t.linear() = rotation();
    t.translation() = position;
    return t;
  }
  /// Maps a point given in frame b into frame a.
  [[nodiscard]] Vec3 apply(const Vec3& p_b) const { return orientation * p_b + position; }
  /// T_a_b * T_b_c = T_a_c.
  [[nodiscard]] Pose operator*(const Pose& b_c) const {
    return Pose(position + orientation * b_c.position, orientation * b_c.orientation);
  }
  [[nodiscard]] Pose inverse() const {
    const Quat qi = orientation.conjugate();
    return Pose(-(qi * position), qi);
  }
  /// The z axis of frame b in frame a (the optical axis for a scanner frame).
  [[nodiscard]] Vec3 z_axis() const { return orientation * Vec3::UnitZ(); }
};

/// Axis-aligned bounding box; empty when min > max.
struct BoundingBox {
  Vec3 min = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 max = Vec3::Constant(-std::numeric_limits<double>::infinity());

  void extend(const Vec3& p) {
    min = min.cwiseMin(p);
    max = max.cwiseMax(p);
  }
  [[nodiscard]] bool empty() const { return (min.array() > max.array()).any(); }
  [[nodiscard]] Vec3 size() const { return empty() ? Vec3::Zero() : Vec3(max - min); }
  [[nodiscard]] Vec3 center() const { return empty() ? Vec3::Zero() : Vec3(0.5 * (min + max)); }
  [[nodiscard]] double diagonal() const { return size().norm(); }
};

/// A pose whose z axis points along `axis` (unit), with a deterministic choice of x, then rotated
/// by `roll` radians about that axis.
Pose pose_looking_along(const Vec3& origin, const Vec3& axis, double roll = 0.0);

}  // namespace sightline
