// Robot programs of a planned tour (SPEC section 14): ABB RAPID modules, KUKA KRL (.src + .dat),
// FANUC TP (.ls), joint trajectories as CSV, and ROS-shaped YAML exports (geometry_msgs/PoseArray,
// trajectory_msgs/JointTrajectory). Joint values come in radians (URDF joint values) and are
// written in the controller's degrees: ABB and KUKA axis values are the URDF values, FANUC's J3 is
// deg(q3 - q2) (data/robots/README.md). Layout: docs/motion.md and docs/cell.md.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "sightline/core/geometry.hpp"

namespace sightline::io {

/// The robot controller a cell's programs are written for (cell YAML `controller`).
enum class ControllerFamily { kAbb, kKuka, kFanuc };

/// "abb", "kuka", "fanuc".
[[nodiscard]] std::string to_string(ControllerFamily family);
/// Parses "abb" / "kuka" / "fanuc"; false (out untouched) for anything else.
[[nodiscard]] bool parse_controller_family(const std::string& text, ControllerFamily& out);

/// What a program does at each capture, after the exact stop (cell YAML `capture_trigger`):
/// wait `settle`, pulse output `output` for `pulse`, wait `wait`, then (if done_input > 0) wait
/// for that input. Signals: RAPID do<N> / di<N>, KRL $OUT[N] / $IN[N], TP DO[N] / DI[N].
struct CaptureTrigger {
  int output = 1;       // digital output number, >= 1
  double pulse = 0.1;   // s, pulse length, > 0
  double settle = 0.2;  // s, wait between the stop and the pulse, >= 0
  double wait = 0.8;    // s, wait after the pulse (the exposure), >= 0; settle + wait = 1 s,
                        // the cycle-time model's default capture time
  int done_input = 0;   // digital input waited for after `wait` (capture done); 0 = none

  /// The problem in words, empty if fine.
  [[nodiscard]] std::string validate() const;
};

struct ProgramWaypoint {
  JointVector joints;            // rad, exactly 6 axes
  bool capture = false;          // the robot stops here (fine) and the scanner captures
  std::vector<double> external;  // rad, external axes (e.g. a turntable) driven by this task:
                                 // degrees as RAPID eax_a.. (others 9E9) / KRL E1..; at most 6
  double time = 0.0;             // s from the program start (CSV and ROS trajectory only)
  // What the timing model assumes for the move INTO this waypoint (RobotProgram::timed; 0 for
  // the first waypoint of a leg, a null move):
  double move_time = 0.0;          // s, corner time to corner time
  double tcp_speed = 0.0;          // m/s, peak tool0 speed (RAPID speeddata v_tcp)
  double orientation_speed = 0.0;  // rad/s, peak tool0 reorientation speed (v_ori)
  double external_speed = 0.0;     // rad/s, peak external axis speed (v_reax)
  // And at this waypoint: whether the motion stops (fine), and else its blend.
  bool stop = true;
  double corner_factor = 0.0;  // fraction of full speed kept through the corner (TP CNT)
  double blend_axis = 0.0;     // rad, largest axis distance from the corner where the blend
                               // begins or ends (KRL $APO.CPTP)
  double blend_tcp = 0.0;      // m, tool0 distance from the corner where it begins or ends
                               // (RAPID zonedata)
};

/// A timed sample of a program's motion (the trajectory CSV).
struct ProgramSample {
  double time = 0.0;  // s from the program start
  std::size_t leg = 0;
  JointVector joints;            // rad, 6 axes
  std::vector<double> external;  // rad
};

/// One robot's program: a list of legs (e.g. the path to each view), each a list of waypoints.
struct RobotProgram {
  std::string task = "T_ROB1";  // RAPID task name (an identifier), e.g. T_ROB1 scanner arm
  std::string robot;            // free text for the header comment, e.g. "IRB 6700 (scanner)"
  std::vector<std::vector<ProgramWaypoint>> legs;
  // Optional (empty = not given): the 6 URDF joint names then one name per external axis (the
  // ROS trajectory's joint_names; default joint_1..joint_6, external_1..), and the controller's
  // range of the same axes in URDF radians (KRL and TP writers: a value outside is an error).
  std::vector<std::string> joint_names;
  std::vector<double> lower, upper;  // rad
  // true: the waypoints carry the timing model's moves (move_time, speeds, stop and blends) and
  // the writers command them (RAPID speeddata and zonedata per move, AccSet; KRL C_PTP with
  // $APO.CPTP per corner, $VEL_AXIS / $ACC_AXIS; TP CNT per corner, speed %, ACC); false: the
  // writers' fixed options (v500, z10, ...).
  bool timed = false;
  double speed_fraction = 1.0;         // of each axis' maximum speed the model assumed
  double acceleration_fraction = 1.0;  // of each axis' acceleration the model assumed
  std::vector<ProgramSample> samples;  // timed samples of the motion (CSV), may be empty
};

/// Percent of a fraction for the controllers' overrides: round(100 f) in 1..100.
[[nodiscard]] int percent(double fraction);
/// KRL $APO.CPTP of a blend beginning `blend_axis` rad from the corner: its percent of the
/// default approximation distance $APO_DIS_PTP = 90 deg, in 1..100.
[[nodiscard]] int krl_cptp_percent(double blend_axis);
/// TP CNT of a corner passed at `corner_factor` of full speed: round(100 lambda) in 1..100.
[[nodiscard]] int tp_cnt(double corner_factor);

/// The largest standard RAPID zone (z0, z1, z5, z10, ... z200) whose TCP radius is at most
/// `radius_mm` (z0 below 1 mm).
[[nodiscard]] std::string rapid_zone_at_most(double radius_mm);

/// RAPID speeddata values [v_tcp mm/s, v_ori deg/s, v_leax mm/s, v_reax deg/s] of a timed move:
/// the model's peaks rounded up to whole units (at least 1), v_leax 5000 (no linear external
/// axis), v_reax 1000 without an external axis.
[[nodiscard]] std::array<double, 4> rapid_speed_values(const ProgramWaypoint& wp);

struct RapidOptions {
  std::string speed = "v500";  // speeddata of every MoveAbsJ
  std::string zone = "z10";    // zonedata at intermediate waypoints (captures and the end: fine)
  std::string tool = "tool0";  // tooldata
  double capture_wait = 1.0;   // s: WaitTime at each capture in the first (scanner) task, 0 = none
  std::string proc = "main";   // name of the PROC
  bool use_trigger = false;    // true: the first task runs `trigger` at each capture (WaitTime
  CaptureTrigger trigger;      // settle, PulseDO do<N>, WaitTime wait, WaitDI); capture_wait unused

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
/// (0-based leg and waypoint indices; robot = task name), and when a program has timed samples
/// one row per sample between them (waypoint -1, capture 0), in time order per program.
[[nodiscard]] std::string trajectory_csv(const std::vector<RobotProgram>& programs);

/// Writes <dir>/<task>.mod per program (multimove if two or more, else single-arm) atomically;
/// returns the paths written.
std::vector<std::filesystem::path> write_rapid_modules(const std::filesystem::path& dir,
                                                       const std::vector<RobotProgram>& programs,
                                                       const RapidOptions& options = {});

/// Writes trajectory_csv(programs) to `path` atomically.
void write_trajectory_csv(const std::filesystem::path& path,
                          const std::vector<RobotProgram>& programs);

// ---------------------------------------------------------------------------------------------
// KUKA KRL (KR C4 style): NAME.dat declares one AXIS (E6AXIS with external axes: E1..) per
// waypoint in degrees; NAME.src runs BAS #INITMOV, sets the axis speeds, PTPs to every waypoint
// (exact stop at captures and at the end; C_PTP elsewhere only if approximation_percent > 0) and
// runs the trigger at each capture (WAIT SEC settle, PULSE($OUT[N]), WAIT SEC wait, WAIT FOR).

struct KrlOptions {
  std::string name = "sightline";  // DEF / DEFDAT name and file stem: a KRL name (<= 24 chars)
  int axis_speed_percent = 100;    // $VEL_AXIS[1..6] and $VEL_EXTAX[..], % of each axis maximum
  int approximation_percent = 0;   // $APO.CPTP at intermediate waypoints, 0 = exact stop everywhere
  CaptureTrigger trigger;

  /// The problem in words, empty if fine (name, percentages in 1..100 / 0..100, trigger).
  [[nodiscard]] std::string validate() const;
};

struct KrlProgram {
  std::string src, dat;  // file contents
};

/// One robot's KRL program. Throws Error on invalid input, more than 6 external axes, or a joint
/// outside program.lower/upper (when given).
[[nodiscard]] KrlProgram krl_program(const RobotProgram& program, const KrlOptions& options = {});

/// Writes <dir>/<name>.src and <dir>/<name>.dat atomically; returns both paths.
std::vector<std::filesystem::path> write_krl_program(const std::filesystem::path& dir,
                                                     const RobotProgram& program,
                                                     const KrlOptions& options = {});

// ---------------------------------------------------------------------------------------------
// FANUC TP, ASCII listing (.ls; compile with MakeTP or load on an ASCII-capable controller):
// /PROG /ATTR /MN /POS /END, `J P[n] x% FINE` (CNT at intermediate waypoints if cnt > 0), one
// joint-representation P[] per waypoint with J3 = deg(q3 - q2), and the trigger at each capture
// (WAIT settle, DO[N]=PULSE, WAIT wait, WAIT DI[M]=ON). External axes are not supported.

struct TpOptions {
  std::string name = "SIGHTLINE";  // /PROG name and file stem: letters, digits, '_' (<= 36)
  int speed_percent = 100;         // J moves, % of the joint maximum, 1..100
  int cnt = 0;                     // CNT at intermediate waypoints, 0 = FINE everywhere
  int uframe = 0;                  // UFRAME_NUM and UF of every P[], 0..9
  int utool = 1;                   // UTOOL_NUM and UT of every P[], 1..10
  CaptureTrigger trigger;

  /// The problem in words, empty if fine.
  [[nodiscard]] std::string validate() const;
};

/// One robot's TP listing. Throws Error on invalid input, external axes, or a joint outside
/// program.lower/upper (when given; J3 is checked both as q3 and as FANUC's q3 - q2).
[[nodiscard]] std::string tp_program(const RobotProgram& program, const TpOptions& options = {});

/// Writes <dir>/<name>.ls atomically; returns its path.
std::filesystem::path write_tp_program(const std::filesystem::path& dir,
                                       const RobotProgram& program, const TpOptions& options = {});

/// The controller's joint values (degrees) of URDF joints q (rad): degrees, and for FANUC
/// J3 = deg(q3 - q2).
[[nodiscard]] std::vector<double> controller_degrees(ControllerFamily family,
                                                     const std::vector<double>& q);

/// The programs of one cell for its controller, written beside the plan: ABB -> <task>.mod per
/// program (MultiMove when two or more); KUKA -> <stem>.src/.dat; FANUC -> <STEM>.ls (KUKA and
/// FANUC take exactly one program; `stem` is made a valid program name). Every program runs
/// `trigger` at its captures (ABB: the first task). Returns the written paths. Throws Error
/// naming the file on any problem.
std::vector<std::filesystem::path> write_robot_programs(const std::filesystem::path& dir,
                                                        const std::string& stem,
                                                        ControllerFamily family,
                                                        const std::vector<RobotProgram>& programs,
                                                        const CaptureTrigger& trigger);

// ---------------------------------------------------------------------------------------------
// ROS-shaped exports (YAML as `ros2 topic echo` prints the messages). Frames follow REP-103
// (metres, right-handed, quaternions x y z w); the scanner frame has its optical axis along z.

/// A list of poses in one frame: geometry_msgs/PoseArray.
struct PoseList {
  std::string frame_id;  // e.g. "part", "base_link"
  std::vector<Iso3> poses;
};

/// geometry_msgs/PoseArray YAML: header {stamp, frame_id}, poses [{position, orientation}].
[[nodiscard]] std::string pose_array_yaml(const PoseList& poses);

/// trajectory_msgs/JointTrajectory YAML of one program: joint_names (program.joint_names or
/// joint_1..6, external_1..), one point per waypoint (positions in rad: URDF values, no
/// controller coupling), time_from_start {sec, nanosec} from the waypoint times. A waypoint equal
/// to the previous one in time and positions is written once; times must not decrease (Error).
[[nodiscard]] std::string joint_trajectory_yaml(const RobotProgram& program);

/// Writes <stem>_views_<frame>.yaml per pose list and <stem>_trajectory_<task>.yaml per program
/// (atomically); returns the paths.
std::vector<std::filesystem::path> write_ros_exports(const std::filesystem::path& dir,
                                                     const std::string& stem,
                                                     const std::vector<PoseList>& poses,
                                                     const std::vector<RobotProgram>& programs);

}  // namespace sightline::io
