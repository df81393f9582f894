// Cell description: the cell's kinematics (its YAML reading is in cell_yaml.cpp).
#include "sightline/robot/cell.hpp"

#include <algorithm>
#include <cmath>
#include <map>

#include "sightline/core/error.hpp"
#include "sightline/core/units.hpp"
#include "sightline/mesh/mesh_io.hpp"
#include "sightline/mesh/shapes.hpp"

namespace sightline {

Iso3 pose_from_xyz_rpy(const Vec3& xyz, const Vec3& rpy) {
  Iso3 t = Iso3::Identity();
  t.linear() =
      (Eigen::AngleAxisd(rpy.z(), Vec3::UnitZ()) * Eigen::AngleAxisd(rpy.y(), Vec3::UnitY()) *
       Eigen::AngleAxisd(rpy.x(), Vec3::UnitX()))
          .toRotationMatrix();
  t.translation() = xyz;
  return t;
}

// ---------------------------------------------------------------------------------------------
// Kinematics of the cell.

int Cell::num_axes() const {
  return 6 * static_cast<int>(robots.size()) + (part.mount == PartMount::kTurntable ? 1 : 0);
}

int Cell::turntable_axis() const {
  return part.mount == PartMount::kTurntable ? 6 * static_cast<int>(robots.size()) : -1;
}

std::vector<std::string> Cell::axis_names() const {
  std::vector<std::string> out;
  for (const CellRobot& r : robots) {
    for (int j = 0; j < 6; ++j) {
      out.push_back(r.name + "/" +
                    (r.model ? r.model->joint_names()[j] : "joint_" + std::to_string(j + 1)));
    }
  }
  if (turntable_axis() >= 0) out.emplace_back("turntable");
  return out;
}

std::vector<double> Cell::axis_lower() const {
  std::vector<double> out;
  for (const CellRobot& r : robots)
    out.insert(out.end(), r.limits.lower.begin(), r.limits.lower.end());
  if (turntable_axis() >= 0) out.push_back(part.turntable.lower);
  return out;
}

std::vector<double> Cell::axis_upper() const {
  std::vector<double> out;
  for (const CellRobot& r : robots)
    out.insert(out.end(), r.limits.upper.begin(), r.limits.upper.end());
  if (turntable_axis() >= 0) out.push_back(part.turntable.upper);
  return out;
}

std::vector<double> Cell::axis_speeds() const {
  std::vector<double> out;
  for (const CellRobot& r : robots) {
    out.insert(out.end(), r.limits.max_speed.begin(), r.limits.max_speed.end());
  }
  if (turntable_axis() >= 0) out.push_back(part.turntable.max_speed);
  return out;
}

std::vector<double> Cell::axis_accelerations() const {
  std::vector<double> out;
  for (const CellRobot& r : robots) {
    for (int j = 0; j < 6; ++j) {
      out.push_back(r.max_acceleration[j] > 0 ? r.max_acceleration[j]
                                              : r.limits.max_speed[j] / kDefaultRampSeconds);
    }
  }
  if (turntable_axis() >= 0) {
    const Turntable& t = part.turntable;
    out.push_back(t.max_acceleration > 0 ? t.max_acceleration : t.max_speed / kDefaultRampSeconds);
  }
  return out;
}

std::string CellMotion::validate() const {
  if (!(speed_fraction > 0 && speed_fraction <= 1))
    return "motion: speed_percent must be in (0, 100]";
  if (!(acceleration_fraction > 0 && acceleration_fraction <= 1))
    return "motion: acceleration_percent must be in (0, 100]";
  return {};
}

bool Cell::within_limits(const CellConfiguration& q) const {
  if (static_cast<int>(q.size()) != num_axes()) return false;
  const auto lo = axis_lower(), hi = axis_upper();
  for (std::size_t i = 0; i < q.size(); ++i) {
    if (!(q[i] >= lo[i] && q[i] <= hi[i])) return false;
  }
  return true;
}

Joints Cell::robot_joints(const CellConfiguration& q, int robot) const {
  Joints j{};
  for (int i = 0; i < 6; ++i) j[i] = q.at(static_cast<std::size_t>(axis_offset(robot) + i));
  return j;
}

Iso3 Cell::world_T_tool0(const CellConfiguration& q, int robot) const {
  const CellRobot& r = robots.at(static_cast<std::size_t>(robot));
  return r.world_T_base * forward_kinematics(r.opw, robot_joints(q, robot));
}

Iso3 Cell::world_T_part(const CellConfiguration& q) const {
  switch (part.mount) {
    case PartMount::kRobot:
      return world_T_tool0(q, part.robot) * part.tool0_T_part;
    case PartMount::kTable:
      return part.world_T_part;
    case PartMount::kTurntable: {
      const double a = q.at(static_cast<std::size_t>(turntable_axis()));
      return part.turntable.world_T_axis * Eigen::AngleAxisd(a, Vec3::UnitZ()) *
             part.turntable.table_T_part;
    }
  }
  return Iso3::Identity();
}

Iso3 Cell::world_T_scanner(const CellConfiguration& q) const {
  return world_T_tool0(q, scanner.robot) * scanner.tool0_T_scanner;
}

Iso3 Cell::part_T_scanner(const CellConfiguration& q) const {
  return world_T_part(q).inverse() * world_T_scanner(q);
}

Iso3 Cell::base_T_scanner(const CellConfiguration& q) const {
  return robots.at(static_cast<std::size_t>(scanner.robot)).world_T_base.inverse() *
         world_T_scanner(q);
}

void describe_program_axes(const Cell& cell, int robot, bool with_turntable,
                           io::RobotProgram& program) {
  const CellRobot& r = cell.robots.at(static_cast<std::size_t>(robot));
  program.joint_names = r.model ? r.model->joint_names() : std::vector<std::string>{};
  if (program.joint_names.size() != 6) {
    program.joint_names.clear();
    for (int j = 1; j <= 6; ++j) program.joint_names.push_back("joint_" + std::to_string(j));
  }
  program.lower.assign(r.limits.lower.begin(), r.limits.lower.end());
  program.upper.assign(r.limits.upper.begin(), r.limits.upper.end());
  if (with_turntable && cell.turntable_axis() >= 0) {
    program.joint_names.emplace_back("turntable");
    program.lower.push_back(cell.part.turntable.lower);
    program.upper.push_back(cell.part.turntable.upper);
  }
}

std::vector<io::PoseList> view_pose_lists(const Cell& cell,
                                          const std::vector<CellConfiguration>& configurations) {
  io::PoseList part{"part", {}}, base{"base_link", {}};
  for (const CellConfiguration& q : configurations) {
    part.poses.push_back(cell.part_T_scanner(q));
    base.poses.push_back(cell.base_T_scanner(q));
  }
  return {part, base};
}

std::string Cell::validate() const {
  const int n = static_cast<int>(robots.size());
  if (n == 0) return "the cell has no robot";
  for (const CellRobot& r : robots) {
    if (!r.model) return "robot '" + r.name + "' has no URDF model";
    if (r.model->dof() != 6) return "robot '" + r.name + "' does not have 6 axes";
    if (auto e = r.opw.validate(); !e.empty()) return "robot '" + r.name + "': " + e;
    if (auto e = r.limits.validate(); !e.empty()) return "robot '" + r.name + "': " + e;
    for (double a : r.max_acceleration) {
      if (!(a >= 0) || !std::isfinite(a)) return "robot '" + r.name + "': negative acceleration";
    }
  }
  if (scanner.robot < 0 || scanner.robot >= n) return "the scanner is not mounted on a robot";
  if (!(scanner.box_size.array() >= 0).all()) return "the scanner box has a negative side";
  if (part.mount == PartMount::kRobot) {
    if (part.robot < 0 || part.robot >= n) return "the part robot index is out of range";
    if (part.robot == scanner.robot) return "the part and the scanner are on the same robot";
  }
  if (part.mount == PartMount::kTurntable) {
    const Turntable& t = part.turntable;
    if (!(t.lower <= t.upper)) return "turntable: lower limit above the upper limit";
    if (!(t.max_speed > 0)) return "turntable: speed must be > 0";
    if (!(t.max_acceleration >= 0) || !std::isfinite(t.max_acceleration))
      return "turntable: acceleration must be >= 0";
    if (!(t.radius >= 0 && t.thickness >= 0)) return "turntable: negative radius or thickness";
  }
  if (static_cast<int>(home.size()) != num_axes()) {
    return "home has " + std::to_string(home.size()) + " axes, the cell has " +
           std::to_string(num_axes());
  }
  if (!within_limits(home)) return "home is outside the joint limits";
  if (auto e = trigger.validate(); !e.empty()) return e;
  if (auto e = motion.validate(); !e.empty()) return e;
  if (!(sampling.size.array() >= 0).all() || !sampling.size.allFinite()) {
    return "sampling: size must be finite and >= 0";
  }
  if (!(sampling.range.array() >= 0).all() || !sampling.range.allFinite()) {
    return "sampling: range must be finite and >= 0";
  }
  return {};
}

// ---------------------------------------------------------------------------------------------
// YAML.

}  // namespace sightline
