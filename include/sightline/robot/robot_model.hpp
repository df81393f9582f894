// A robot arm read from a URDF: the serial chain base_link..tool0, the links that hang off it
// through mimic joints (the IRB 6700's counterbalance), and each link's collision geometry.
// Fixed joints are folded into their parent link, so every kept link moves with one joint.
// Units: metres, radians. See docs/cell.md.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "sightline/core/geometry.hpp"
#include "sightline/mesh/mesh.hpp"
#include "sightline/robot/kinematics.hpp"

namespace sightline {

/// One collision shape of a link, in the link frame.
struct CollisionShape {
  enum class Kind { kMesh, kBox, kCylinder, kSphere };
  Kind kind = Kind::kMesh;
  Iso3 link_T_shape = Iso3::Identity();  // the URDF <origin> (and any folded fixed joints)
  /// kMesh: the triangles in the shape frame, the URDF scale applied (m). kBox, kCylinder and
  /// kSphere: a closed tessellation of the primitive, so every consumer can treat shapes alike.
  TriangleMesh mesh;
  Vec3 size = Vec3::Zero();    // kBox: full sides; kCylinder: (radius, radius, length);
                               // kSphere: (radius, radius, radius); kMesh: the URDF scale
  std::filesystem::path file;  // kMesh: the resolved mesh file
};

/// A link of the chain, with the joint that moves it relative to its parent.
struct RobotLink {
  enum class JointType { kFixed, kRevolute, kPrismatic };

  std::string name;
  int parent = -1;                         // index in RobotModel::links(); -1 for the root
  std::string joint;                       // name of the moving joint ("" for the root)
  JointType type = JointType::kFixed;      // kFixed only for the root
  Iso3 parent_T_joint = Iso3::Identity();  // the joint origin, fixed joints above it folded in
  Vec3 axis = Vec3::UnitZ();               // unit, in the joint frame
  int actuated = -1;                       // index 0..dof-1 of the actuated joint driving it, or
                                           // of the joint it mimics
  double multiplier = 1.0;                 // value = multiplier * q[actuated] + offset
  double offset = 0.0;                     //   (1, 0 for an actuated joint)
  bool mimic = false;
  std::vector<CollisionShape> shapes;  // link frame; fixed children's shapes folded in
};

/// The serial chain of a 6-axis (or n-axis) arm.
class RobotModel {
 public:
  /// Reads `urdf` (collision meshes resolved relative to its folder, metres). Throws
  /// sightline::Error "FILE: problem" if the URDF does not parse, a link or joint is missing, the
  /// links between `base` and `tip` are not a serial chain of revolute/prismatic/fixed joints, a
  /// movable joint off the chain is not a mimic of a chain joint, or a mesh file is missing or
  /// unreadable (naming that file).
  static RobotModel load(const std::filesystem::path& urdf, const std::string& base = "base_link",
                         const std::string& tip = "tool0");
  /// The same from URDF text; `directory` resolves relative mesh paths, `name` labels errors.
  static RobotModel from_string(const std::string& urdf_xml, const std::filesystem::path& directory,
                                const std::string& name, const std::string& base = "base_link",
                                const std::string& tip = "tool0");

  [[nodiscard]] const std::string& name() const { return name_; }
  /// Links in topological order (a parent before its children); links()[0] is the base.
  [[nodiscard]] const std::vector<RobotLink>& links() const { return links_; }
  /// Number of actuated joints on the chain base..tip.
  [[nodiscard]] int dof() const { return static_cast<int>(joint_names_.size()); }
  [[nodiscard]] const std::vector<std::string>& joint_names() const { return joint_names_; }
  /// Index of the link that tool0 is rigidly attached to (link_6) and the fixed transform.
  [[nodiscard]] int tip_link() const { return tip_link_; }
  [[nodiscard]] const Iso3& tip_link_T_tip() const { return tip_offset_; }
  /// Link index by name (-1 if absent; folded fixed links are absent).
  [[nodiscard]] int link_index(const std::string& name) const;
  /// Limits of the actuated joints from the URDF (position rad, speed rad/s). Needs dof() == 6.
  [[nodiscard]] JointLimits limits() const;
  [[nodiscard]] const std::vector<double>& lower() const { return lower_; }
  [[nodiscard]] const std::vector<double>& upper() const { return upper_; }
  [[nodiscard]] const std::vector<double>& max_speed() const { return speed_; }

  /// base_T_link for every link for actuated values q[0..dof-1]; `out` is resized.
  void link_poses(const double* q, std::vector<Iso3>& out) const;
  /// base_T_tip (tool0).
  [[nodiscard]] Iso3 tip_pose(const double* q) const;
  [[nodiscard]] Iso3 tip_pose(const Joints& q) const { return tip_pose(q.data()); }

 private:
  std::string name_;
  std::vector<RobotLink> links_;
  std::vector<std::string> joint_names_;
  std::vector<double> lower_, upper_, speed_;
  int tip_link_ = 0;
  Iso3 tip_offset_ = Iso3::Identity();
};

/// The transform of a joint of `type` about/along unit `axis` by `value` (rad or m).
[[nodiscard]] Iso3 joint_motion(RobotLink::JointType type, const Vec3& axis, double value);

}  // namespace sightline
