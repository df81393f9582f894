// A robot cell (SPEC 11): robots with their base poses, the scanner on one robot's tool0, the
// part on another robot's tool0, on a fixed table or on a turntable, the home configuration,
// obstacles and the sampling region of the part arm's flange. Read from YAML (docs/cell.md).
//
// Axis layout of a CellConfiguration: the axes of every robot in the order of the cell's
// `robots` list (6 each), then the turntable axis if there is one. Units: rad (the YAML gives
// degrees). The bundled abb-dual lists the part arm (IRB 4600) first, then the scanner arm.
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "sightline/core/geometry.hpp"
#include "sightline/io/robot_programs.hpp"
#include "sightline/mesh/mesh.hpp"
#include "sightline/robot/kinematics.hpp"
#include "sightline/robot/robot_model.hpp"

namespace sightline {

/// All axes of the cell (rad), in the layout above.
using CellConfiguration = JointVector;

struct CellRobot {
  std::string name;
  std::filesystem::path urdf;               // resolved path
  std::shared_ptr<const RobotModel> model;  // the URDF chain (collision geometry)
  OpwParameters opw;                        // analytic IK/FK; checked against the chain on load
  std::string opw_preset;                   // preset name, "" when given explicitly
  JointLimits limits;                       // from the URDF
  // rad/s^2 per axis: YAML `acceleration_deg`; default max_speed / kDefaultRampSeconds. No
  // vendor publishes these: the bundled values are estimates (docs/motion.md).
  std::array<double, 6> max_acceleration{};
  bool acceleration_given = false;  // true when the YAML gave acceleration_deg
  Iso3 world_T_base = Iso3::Identity();
};

struct ScannerMount {
  int robot = -1;                           // index into Cell::robots
  Iso3 tool0_T_scanner = Iso3::Identity();  // the hand-eye transform
  Vec3 box_size = Vec3(0.25, 0.12, 0.15);   // m, full sides of the scanner's collision box
  Iso3 tool0_T_box = Iso3::Identity();      // pose of the box centre in tool0
};

struct Turntable {
  Iso3 world_T_axis = Iso3::Identity();  // the table turns about this frame's z axis
  double lower = -3.14159265358979;      // rad
  double upper = 3.14159265358979;       // rad
  double max_speed = 1.5707963267949;    // rad/s
  double max_acceleration = 0.0;         // rad/s^2; 0 = max_speed / kDefaultRampSeconds
  Iso3 table_T_part = Iso3::Identity();  // the part on the table (table frame at angle 0 = axis)
  double radius = 0.0;                   // m, collision disc of the table (0 = none); its top
  double thickness = 0.0;                // face is the axis frame's z = 0 plane
};

enum class PartMount { kRobot, kTable, kTurntable };

/// An axis without an acceleration in the cell data reaches its full speed in this time (s):
/// acceleration = max_speed / kDefaultRampSeconds (an estimate, docs/motion.md).
inline constexpr double kDefaultRampSeconds = 0.5;

/// How the cell's programs move (YAML `motion`), and so what the timing model assumes.
struct CellMotion {
  double speed_fraction = 1.0;         // of every axis' max speed (program override), (0, 1]
  double acceleration_fraction = 1.0;  // of every axis' acceleration, (0, 1]
  bool blend = true;                   // zones at intermediate waypoints (false: fine at each)

  [[nodiscard]] std::string validate() const;
};

struct PartHolder {
  PartMount mount = PartMount::kTable;
  int robot = -1;                        // kRobot: index into Cell::robots
  Iso3 tool0_T_part = Iso3::Identity();  // kRobot: the mounting transform
  Iso3 world_T_part = Iso3::Identity();  // kTable
  Turntable turntable;                   // kTurntable
};

/// A static obstacle, its triangles in the world frame.
struct Obstacle {
  std::string name;
  TriangleMesh mesh;             // world frame (boxes too, tessellated)
  bool floor = false;            // the floor: robot bases (and the turntable) stand on it, exempt
  bool box = false;              // a solid box (the floor is one): box_size at world_T_box
  Vec3 box_size = Vec3::Zero();  // m, full sides
  Iso3 world_T_box = Iso3::Identity();  // box centre
};

/// Redundancy sampling of the part arm's tool0 (flange) pose in the world.
struct FlangeSampling {
  Vec3 center = Vec3::Zero();       // m, world
  Vec3 size = Vec3::Constant(0.5);  // m, full sides of the position box
  Vec3 rpy = Vec3::Zero();          // rad, nominal orientation (roll, pitch, yaw)
  Vec3 range = Vec3::Zero();        // rad, +- deviation about tool0's x, y, z
};

struct Cell {
  std::string name;
  std::filesystem::path source;  // the YAML file ("" if built in code)
  std::vector<CellRobot> robots;
  ScannerMount scanner;
  PartHolder part;
  TriangleMesh part_mesh;  // in the part frame (the frame of the viewpoints T_part_scanner)
  std::vector<Obstacle> obstacles;
  CellConfiguration home;  // rad
  FlangeSampling sampling;
  io::ControllerFamily controller = io::ControllerFamily::kAbb;  // YAML `controller`, default abb
  io::CaptureTrigger trigger;  // YAML `capture_trigger`, defaults of io::CaptureTrigger
  CellMotion motion;           // YAML `motion`

  [[nodiscard]] int num_axes() const;
  /// First axis of robot r in a CellConfiguration.
  [[nodiscard]] int axis_offset(int robot) const { return 6 * robot; }
  /// Index of the turntable axis, -1 if none.
  [[nodiscard]] int turntable_axis() const;
  [[nodiscard]] std::vector<std::string> axis_names() const;     // "robot/joint_1", "turntable"
  [[nodiscard]] std::vector<double> axis_lower() const;          // rad
  [[nodiscard]] std::vector<double> axis_upper() const;          // rad
  [[nodiscard]] std::vector<double> axis_speeds() const;         // rad/s (the tour's omega)
  [[nodiscard]] std::vector<double> axis_accelerations() const;  // rad/s^2 (defaults applied)
  /// Whether every axis is within its limits (inclusive).
  [[nodiscard]] bool within_limits(const CellConfiguration& q) const;

  /// Robot r's joints within q.
  [[nodiscard]] Joints robot_joints(const CellConfiguration& q, int robot) const;
  /// world_T_tool0 of robot r (OPW forward kinematics).
  [[nodiscard]] Iso3 world_T_tool0(const CellConfiguration& q, int robot) const;
  /// world_T_part (part frame) and world_T_scanner for q.
  [[nodiscard]] Iso3 world_T_part(const CellConfiguration& q) const;
  [[nodiscard]] Iso3 world_T_scanner(const CellConfiguration& q) const;
  /// T_part_scanner for q: the viewpoint the configuration realises.
  [[nodiscard]] Iso3 part_T_scanner(const CellConfiguration& q) const;
  /// base_link_T_scanner of the scanner robot for q (the view in the robot's base frame).
  [[nodiscard]] Iso3 base_T_scanner(const CellConfiguration& q) const;

  /// The problem in words, empty if fine (indices, home size and limits, finite values...).
  [[nodiscard]] std::string validate() const;
};

/// Reads a cell YAML (docs/cell.md); URDF and mesh paths are relative to the YAML file. The
/// part mesh (in the part frame, metres) is stored in the cell. Throws sightline::Error
/// "FILE: problem" on any error (including OPW parameters that disagree with the URDF chain).
[[nodiscard]] Cell load_cell(const std::filesystem::path& path, const TriangleMesh& part_mesh);

/// "abb-dual" / "single-turntable" (or any NAME with data_dir/cells/NAME.yaml), else a path to
/// a YAML file. `data_dir` is the project's data directory (source tree or installed).
[[nodiscard]] Cell cell_by_name_or_file(const std::string& name_or_path,
                                        const std::filesystem::path& data_dir,
                                        const TriangleMesh& part_mesh);

/// Names of the bundled cells under data_dir/cells (sorted).
[[nodiscard]] std::vector<std::string> bundled_cells(const std::filesystem::path& data_dir);

/// Fills program.joint_names (robot r's URDF joint names, then "turntable" if `with_turntable`)
/// and program.lower/upper (the same axes' limits, rad), for the KRL/TP range checks and the ROS
/// trajectory.
void describe_program_axes(const Cell& cell, int robot, bool with_turntable,
                           io::RobotProgram& program);

/// The selected views as ROS pose lists (REP-103): T_part_scanner (frame "part") and the scanner
/// robot's base_link_T_scanner (frame "base_link"), one pose per configuration, in order.
[[nodiscard]] std::vector<io::PoseList> view_pose_lists(
    const Cell& cell, const std::vector<CellConfiguration>& configurations);

/// Pose from position (m) and roll-pitch-yaw (rad): R = Rz(yaw) Ry(pitch) Rx(roll) (URDF).
[[nodiscard]] Iso3 pose_from_xyz_rpy(const Vec3& xyz, const Vec3& rpy);

}  // namespace sightline
