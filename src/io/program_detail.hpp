// Private helpers shared by the program writers (robot_programs.cpp, controller_programs.cpp,
// ros_export.cpp): input checks and number formatting.
#pragma once

#include <cctype>
#include <cmath>
#include <cstdio>
#include <string>

#include "sightline/io/robot_programs.hpp"

namespace sightline::io::detail {

inline bool is_identifier(const std::string& s, std::size_t max_size = 32) {
  if (s.empty() || s.size() > max_size || !std::isalpha(static_cast<unsigned char>(s[0])))
    return false;
  for (char c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
  }
  return true;
}

/// printf("%.<decimals>f") without "-0.000".
inline std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  std::string s(buf);
  if (s.find_first_not_of("-0.") == std::string::npos && s[0] == '-') s.erase(0, 1);
  return s;
}

/// The first problem of a program's waypoints (6 finite joints, finite time, <= 6 finite
/// external values), empty if fine. `check_task_identifier`: the task must be a RAPID name.
std::string problem_of(const RobotProgram& p, bool check_task_identifier = true);

inline std::size_t count_captures(const RobotProgram& p) {
  std::size_t n = 0;
  for (const auto& leg : p.legs) {
    for (const auto& w : leg) n += w.capture ? 1 : 0;
  }
  return n;
}

inline std::size_t count_waypoints(const RobotProgram& p) {
  std::size_t n = 0;
  for (const auto& leg : p.legs) n += leg.size();
  return n;
}

}  // namespace sightline::io::detail
