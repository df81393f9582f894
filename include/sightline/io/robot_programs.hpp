// Robot programs of a planned tour (SPEC section 14): ABB RAPID modules and joint trajectories as
// CSV. Joint values come in radians and are written in degrees (ABB axis values are the URDF
// joint values in degrees for the reference robots, robots/README.md). Layout: docs/motion.md.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace sightline::io {

struct ProgramWaypoint {
  std::vector<double> joints;    // rad, exactly 6 axes
  bool capture = false;          // the robot stops here (fine) and the scanner captures
  std::vector<double> external;  // rad, external axes (e.g. a turntable) driven by this task:
                                 // written as eax_a.. in degrees (at most 6; others 9E9)
  double time = 0.0;             // s from the program start (only written to the CSV)
};

/// One robot's program: a list of legs (e.g. the path to each view), each a list of waypoints.
struct RobotProgram {
  std::string task = "T_ROB1";  // RAPID task name (an identifier), e.g. T_ROB1 scanner arm
  std::string robot;            // free text for the header comment, e.g. "IRB 6700 (scanner)"
  std::vector<std::vector<ProgramWaypoint>> legs;
};

struct RapidOptions {
  std::string speed = "v500";  // speeddata of every MoveAbsJ
  std::string zone = "z10";    // zonedata at intermediate waypoints (captures and the end: fine)
  std::string tool = "tool0";  // tooldata
  double capture_wait = 1.0;   // s: WaitTime at each capture in the first (scanner) task, 0 = none
  std::string proc = "main";   // name of the PROC

  /// The problem in words, empty if fine (identifiers, capture_wait >= 0).
  [[nodiscard]] std::string validate() const;
};

/// Single-arm variant: one module, no synchronization. Throws Error on invalid input.
[[nodiscard]] std::string rapid_module(const RobotProgram& program,
                                       const RapidOptions& options = {});

/// MultiMove stop-and-scan cell: one module per robot task, in the order given; around capture k
/// every task executes WaitSyncTask sl_sync<k>_in and sl_sync<k>_out on the same task list.
/// Needs at least two programs with distinct task names and the same number of captures.
[[nodiscard]] std::vector<std::string> rapid_multimove_modules(
    const std::vector<RobotProgram>& programs, const RapidOptions& options = {});

/// CSV "robot,time_s,leg,waypoint,capture,j1_deg..j6_deg", one row per waypoint of every program
/// (0-based leg and waypoint indices; robot = task name).
[[nodiscard]] std::string trajectory_csv(const std::vector<RobotProgram>& programs);

/// Writes <dir>/<task>.mod per program (multimove if two or more, else single-arm) atomically;
/// returns the paths written.
std::vector<std::filesystem::path> write_rapid_modules(const std::filesystem::path& dir,
                                                       const std::vector<RobotProgram>& programs,
                                                       const RapidOptions& options = {});

/// Writes trajectory_csv(programs) to `path` atomically.
void write_trajectory_csv(const std::filesystem::path& path,
                          const std::vector<RobotProgram>& programs);

}  // namespace sightline::io
