// ROS-shaped YAML exports: geometry_msgs/PoseArray and trajectory_msgs/JointTrajectory, laid out
// as `ros2 topic echo` prints them (docs/plan-format.md).
#include <cmath>
#include <cstdio>
#include <sstream>

#include "program_detail.hpp"
#include "sightline/core/error.hpp"
#include "sightline/io/atomic_file.hpp"
#include "sightline/io/robot_programs.hpp"

namespace sightline::io {
namespace {

std::string num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  std::string s(buf);
  if (s == "-0") s = "0";
  return s;
}

// YAML single-quoted scalar.
std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

// A frame or task name as part of a file name.
std::string file_part(const std::string& s) {
  std::string out;
  for (char c : s) out += std::isalnum(static_cast<unsigned char>(c)) || c == '-' ? c : '_';
  return out.empty() ? "_" : out;
}

}  // namespace

std::string pose_array_yaml(const PoseList& list) {
  std::ostringstream s;
  s << "header:\n  stamp:\n    sec: 0\n    nanosec: 0\n  frame_id: " << quoted(list.frame_id)
    << "\n";
  s << "poses:" << (list.poses.empty() ? " []" : "") << "\n";
  for (const Iso3& t : list.poses) {
    if (!t.matrix().allFinite()) throw Error("PoseArray export: a non-finite pose");
    const Quat q(t.linear());
    const Vec3 p = t.translation();
    s << "- position:\n    x: " << num(p.x()) << "\n    y: " << num(p.y())
      << "\n    z: " << num(p.z()) << "\n";
    s << "  orientation:\n    x: " << num(q.x()) << "\n    y: " << num(q.y())
      << "\n    z: " << num(q.z()) << "\n    w: " << num(q.w()) << "\n";
  }
  return s.str();
}

std::string joint_trajectory_yaml(const RobotProgram& p) {
  if (auto e = detail::problem_of(p, false); !e.empty())
    throw Error("JointTrajectory export: " + e);
  std::size_t externals = 0;
  for (const auto& leg : p.legs) {
    for (const auto& wp : leg) externals = std::max(externals, wp.external.size());
  }
  std::vector<std::string> names = p.joint_names;
  if (names.empty()) {
    for (int j = 1; j <= 6; ++j) names.push_back("joint_" + std::to_string(j));
  }
  for (std::size_t e = names.size(); e < 6 + externals; ++e)
    names.push_back("external_" + std::to_string(e - 5));
  if (names.size() != 6 + externals) {
    throw Error("JointTrajectory export: " + p.task + " has " + std::to_string(names.size()) +
                " joint names for " + std::to_string(6 + externals) + " axes");
  }
  std::ostringstream s;
  s << "header:\n  stamp:\n    sec: 0\n    nanosec: 0\n  frame_id: ''\n";
  s << "joint_names:\n";
  for (const auto& n : names) s << "- " << quoted(n) << "\n";
  s << "points:\n";
  std::vector<double> last;
  double last_time = -1.0;
  std::size_t written = 0;
  for (std::size_t l = 0; l < p.legs.size(); ++l) {
    for (std::size_t w = 0; w < p.legs[l].size(); ++w) {
      const ProgramWaypoint& wp = p.legs[l][w];
      std::vector<double> q = wp.joints;
      for (std::size_t e = 0; e < externals; ++e)
        q.push_back(e < wp.external.size() ? wp.external[e] : 0.0);
      if (wp.time < last_time || wp.time < 0.0) {
        throw Error("JointTrajectory export: " + p.task + " leg " + std::to_string(l) +
                    " waypoint " + std::to_string(w) + ": time goes backwards");
      }
      if (wp.time == last_time && q == last) continue;  // the same point twice
      if (wp.time == last_time) {
        throw Error("JointTrajectory export: " + p.task + " leg " + std::to_string(l) +
                    " waypoint " + std::to_string(w) + ": two positions at the same time");
      }
      last = q;
      last_time = wp.time;
      double sec = std::floor(wp.time);
      long long nanosec = std::llround((wp.time - sec) * 1e9);
      if (nanosec >= 1000000000LL) {
        sec += 1.0;
        nanosec -= 1000000000LL;
      }
      s << "- positions: [";
      for (std::size_t j = 0; j < q.size(); ++j) s << (j ? ", " : "") << num(q[j]);
      s << "]\n  velocities: []\n  accelerations: []\n  effort: []\n";
      s << "  time_from_start:\n    sec: " << static_cast<long long>(sec)
        << "\n    nanosec: " << nanosec << "\n";
      ++written;
    }
  }
  if (written == 0) throw Error("JointTrajectory export: " + p.task + " has no waypoints");
  return s.str();
}

std::vector<std::filesystem::path> write_ros_exports(const std::filesystem::path& dir,
                                                     const std::string& stem,
                                                     const std::vector<PoseList>& poses,
                                                     const std::vector<RobotProgram>& programs) {
  std::vector<std::pair<std::filesystem::path, std::string>> files;
  const auto make = [&](const std::filesystem::path& path, const auto& build) {
    try {
      files.emplace_back(path, build());
    } catch (const Error& e) {
      throw Error(with_file(path.string(), e.what()));
    }
  };
  for (const PoseList& l : poses) {
    make(dir / (stem + "_views_" + file_part(l.frame_id) + ".yaml"),
         [&] { return pose_array_yaml(l); });
  }
  for (const RobotProgram& p : programs) {
    make(dir / (stem + "_trajectory_" + file_part(p.task) + ".yaml"),
         [&] { return joint_trajectory_yaml(p); });
  }
  std::vector<std::filesystem::path> paths;
  for (const auto& [path, text] : files) {
    write_text_atomically(path, text);
    paths.push_back(path);
  }
  return paths;
}

}  // namespace sightline::io
