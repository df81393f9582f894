// KUKA KRL and FANUC TP writers, the capture trigger and the per-controller dispatch. Syntax and
// joint conventions: data/robots/README.md (KRL, TP sections) and docs/cell.md.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <sstream>

#include "program_detail.hpp"
#include "sightline/core/error.hpp"
#include "sightline/core/units.hpp"
#include "sightline/io/atomic_file.hpp"
#include "sightline/io/robot_programs.hpp"

namespace sightline::io {
namespace {

using detail::count_captures;
using detail::count_waypoints;
using detail::fixed;

constexpr double kRangeSlack = 1e-9;  // rad: the plan's values are inclusive-in-limits

std::string number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// The first joint outside the program's controller range, as a message; empty if none.
// `fanuc`: also J3 as FANUC counts it (q3 - q2) against the J3 range.
std::string range_problem(const RobotProgram& p, const char* axis_prefix, bool fanuc) {
  if (p.lower.empty()) return {};
  for (std::size_t l = 0; l < p.legs.size(); ++l) {
    for (std::size_t w = 0; w < p.legs[l].size(); ++w) {
      const ProgramWaypoint& wp = p.legs[l][w];
      std::vector<double> values = wp.joints;
      values.insert(values.end(), wp.external.begin(), wp.external.end());
      const std::string at =
          p.task + " leg " + std::to_string(l) + " waypoint " + std::to_string(w) + ": ";
      for (std::size_t i = 0; i < values.size(); ++i) {
        if (i >= p.lower.size()) break;
        std::string name = i < 6 ? axis_prefix : "E";  // piecewise: GCC 12 -Wrestrict on "lit" + s
        name += std::to_string(i < 6 ? i + 1 : i - 5);
        const auto check = [&](double v, const std::string& what) -> std::string {
          if (v >= p.lower[i] - kRangeSlack && v <= p.upper[i] + kRangeSlack) return {};
          return at + what + " = " + fixed(rad2deg(v), 3) +
                 " deg is outside the controller range [" + fixed(rad2deg(p.lower[i]), 3) + ", " +
                 fixed(rad2deg(p.upper[i]), 3) + "] deg";
        };
        if (auto e = check(values[i], name); !e.empty()) return e;
        if (fanuc && i == 2) {
          if (auto e = check(values[2] - values[1], "J3 (FANUC, q3 - q2)"); !e.empty()) return e;
        }
      }
    }
  }
  return {};
}

void require(const std::string& prefix, const std::string& problem) {
  if (!problem.empty()) throw Error(prefix + problem);
}

}  // namespace

int percent(double fraction) {
  return static_cast<int>(std::clamp(std::lround(100.0 * fraction), 1L, 100L));
}

int krl_cptp_percent(double blend_axis) {
  return static_cast<int>(std::clamp(std::lround(100.0 * rad2deg(blend_axis) / 90.0), 1L, 100L));
}

int tp_cnt(double corner_factor) {
  return static_cast<int>(std::clamp(std::lround(100.0 * corner_factor), 1L, 100L));
}

namespace {

// A valid program name from a file stem: [A-Za-z0-9_], starting with a letter, at most `max`.
std::string program_name(const std::string& stem, std::size_t max, bool upper) {
  std::string s;
  for (char c : stem) {
    const auto u = static_cast<unsigned char>(c);
    s += std::isalnum(u) ? static_cast<char>(upper ? std::toupper(u) : c) : '_';
  }
  if (s.empty() || !std::isalpha(static_cast<unsigned char>(s[0]))) s = (upper ? "SL_" : "sl_") + s;
  if (s.size() > max) s.resize(max);
  return s;
}

}  // namespace

std::string to_string(ControllerFamily family) {
  switch (family) {
    case ControllerFamily::kAbb:
      return "abb";
    case ControllerFamily::kKuka:
      return "kuka";
    case ControllerFamily::kFanuc:
      return "fanuc";
  }
  return "abb";
}

bool parse_controller_family(const std::string& text, ControllerFamily& out) {
  for (ControllerFamily f :
       {ControllerFamily::kAbb, ControllerFamily::kKuka, ControllerFamily::kFanuc}) {
    if (text == to_string(f)) {
      out = f;
      return true;
    }
  }
  return false;
}

std::string CaptureTrigger::validate() const {
  if (output < 1) return "capture trigger: output must be >= 1";
  if (done_input < 0) return "capture trigger: done_input must be >= 0 (0 = none)";
  if (!(pulse > 0.0) || !std::isfinite(pulse)) return "capture trigger: pulse must be > 0 s";
  if (!(settle >= 0.0) || !std::isfinite(settle)) return "capture trigger: settle must be >= 0 s";
  if (!(wait >= 0.0) || !std::isfinite(wait)) return "capture trigger: wait must be >= 0 s";
  return {};
}

std::vector<double> controller_degrees(ControllerFamily family, const std::vector<double>& q) {
  std::vector<double> d;
  for (double v : q) d.push_back(rad2deg(v));
  if (family == ControllerFamily::kFanuc && q.size() >= 3) d[2] = rad2deg(q[2] - q[1]);
  return d;
}

// ---------------------------------------------------------------------------------------------
// KRL.

std::string KrlOptions::validate() const {
  if (!detail::is_identifier(name, 24)) return "name '" + name + "' is not a KRL name (<= 24)";
  if (axis_speed_percent < 1 || axis_speed_percent > 100)
    return "axis_speed_percent must be in 1..100";
  if (approximation_percent < 0 || approximation_percent > 100)
    return "approximation_percent must be in 0..100";
  return trigger.validate();
}

KrlProgram krl_program(const RobotProgram& p, const KrlOptions& o) {
  const std::string prefix = "KRL export: ";
  require(prefix, o.validate());
  require(prefix, detail::problem_of(p, false));
  require(prefix, range_problem(p, "A", false));
  std::size_t externals = 0;
  for (const auto& leg : p.legs) {
    for (const auto& wp : leg) externals = std::max(externals, wp.external.size());
  }
  const std::size_t total = count_waypoints(p);
  const std::string head =
      "; Generated by Sightline. Robot: " + (p.robot.empty() ? p.task : p.robot) + ", " +
      std::to_string(p.legs.size()) + " legs, " + std::to_string(total) + " waypoints, " +
      std::to_string(count_captures(p)) + " captures.\n";

  std::ostringstream dat;
  dat << "DEFDAT " << o.name << "\n";
  dat << head;
  dat << "; Joint targets in degrees (A_i = URDF joint i"
      << (externals ? ", E1.. external axes" : "") << ").\n";
  dat << "EXT BAS (BAS_COMMAND :IN,REAL :IN )\n";
  std::size_t n = 0;
  for (const auto& leg : p.legs) {
    for (const auto& wp : leg) {
      dat << "DECL " << (externals ? "E6AXIS" : "AXIS") << " XP" << ++n << "={";
      for (int j = 0; j < 6; ++j)
        dat << (j ? "," : "") << "A" << j + 1 << " " << fixed(rad2deg(wp.joints[j]), 4);
      if (externals) {
        for (std::size_t e = 0; e < 6; ++e) {
          dat << ",E" << e + 1 << " "
              << (e < wp.external.size() ? fixed(rad2deg(wp.external[e]), 4) : std::string("0.0"));
        }
      }
      dat << "}\n";
    }
  }
  dat << "ENDDAT\n";

  std::ostringstream src;
  src << "DEF " << o.name << "( )\n";
  src << head;
  src << "GLOBAL INTERRUPT DECL 3 WHEN $STOPMESS==TRUE DO IR_STOPM ( )\n";
  src << "INTERRUPT ON 3\n";
  src << "BAS (#INITMOV,0 )\n";
  src << "BAS (#VEL_PTP,100)\n";
  // A timed program commands the model's speed and acceleration fractions.
  const int vel = p.timed ? percent(p.speed_fraction) : o.axis_speed_percent;
  for (int j = 1; j <= 6; ++j) src << "$VEL_AXIS[" << j << "]=" << vel << "\n";
  for (std::size_t e = 1; e <= externals; ++e) src << "$VEL_EXTAX[" << e << "]=" << vel << "\n";
  if (p.timed) {
    const int acc = percent(p.acceleration_fraction);
    for (int j = 1; j <= 6; ++j) src << "$ACC_AXIS[" << j << "]=" << acc << "\n";
    for (std::size_t e = 1; e <= externals; ++e) src << "$ACC_EXTAX[" << e << "]=" << acc << "\n";
  } else if (o.approximation_percent > 0) {
    src << "$APO.CPTP=" << o.approximation_percent << "\n";
  }
  src << "PTP $AXIS_ACT\n";
  n = 0;
  std::size_t k = 0;
  const CaptureTrigger& t = o.trigger;
  for (std::size_t l = 0; l < p.legs.size(); ++l) {
    src << "; leg " << l << "\n";
    for (const auto& wp : p.legs[l]) {
      ++n;
      const bool stop =
          wp.capture || n == total || (p.timed ? wp.stop : o.approximation_percent == 0);
      if (p.timed && !stop) src << "$APO.CPTP=" << krl_cptp_percent(wp.blend_axis) << "\n";
      src << "PTP XP" << n << (stop ? "" : " C_PTP");
      if (p.timed && wp.move_time > 0.0) src << " ; " << fixed(wp.move_time, 3) << " s";
      src << "\n";
      if (!wp.capture) continue;
      src << "; capture " << k++ << "\n";
      src << "WAIT SEC " << number(t.settle) << "\n";
      src << "PULSE($OUT[" << t.output << "],TRUE," << number(t.pulse) << ")\n";
      if (t.wait > 0.0) src << "WAIT SEC " << number(t.wait) << "\n";
      if (t.done_input > 0) src << "WAIT FOR $IN[" << t.done_input << "]\n";
    }
  }
  src << "END\n";
  return {src.str(), dat.str()};
}

std::vector<std::filesystem::path> write_krl_program(const std::filesystem::path& dir,
                                                     const RobotProgram& program,
                                                     const KrlOptions& options) {
  const std::filesystem::path src = dir / (options.name + ".src"),
                              dat = dir / (options.name + ".dat");
  KrlProgram text;
  try {
    text = krl_program(program, options);
  } catch (const Error& e) {
    throw Error(with_file(src.string(), e.what()));
  }
  write_text_atomically(dat, text.dat);
  write_text_atomically(src, text.src);
  return {src, dat};
}

// ---------------------------------------------------------------------------------------------
// TP.

std::string TpOptions::validate() const {
  if (!detail::is_identifier(name, 36)) return "name '" + name + "' is not a TP program name";
  for (char c : name) {
    if (std::islower(static_cast<unsigned char>(c)))
      return "name '" + name + "' must be upper case";
  }
  if (speed_percent < 1 || speed_percent > 100) return "speed_percent must be in 1..100";
  if (cnt < 0 || cnt > 100) return "cnt must be in 0..100";
  if (uframe < 0 || uframe > 9) return "uframe must be in 0..9";
  if (utool < 1 || utool > 10) return "utool must be in 1..10";
  return trigger.validate();
}

std::string tp_program(const RobotProgram& p, const TpOptions& o) {
  const std::string prefix = "TP export: ";
  require(prefix, o.validate());
  require(prefix, detail::problem_of(p, false));
  for (const auto& leg : p.legs) {
    for (const auto& wp : leg) {
      if (!wp.external.empty()) {
        throw Error(prefix + p.task + " has external axes (not supported by the TP writer)");
      }
    }
  }
  require(prefix, range_problem(p, "J", true));

  std::vector<std::string> mn;  // instructions without line numbers; "J ..." are motions
  mn.push_back("  UFRAME_NUM=" + std::to_string(o.uframe) + " ;");
  mn.push_back("  UTOOL_NUM=" + std::to_string(o.utool) + " ;");
  const std::size_t total = count_waypoints(p);
  std::size_t n = 0, k = 0;
  const CaptureTrigger& t = o.trigger;
  char buf[96];
  for (const auto& leg : p.legs) {
    for (const auto& wp : leg) {
      ++n;
      const bool stop = wp.capture || n == total || (p.timed ? wp.stop : o.cnt == 0);
      const int cnt = p.timed ? tp_cnt(wp.corner_factor) : o.cnt;
      const int speed = p.timed ? percent(p.speed_fraction) : o.speed_percent;
      mn.push_back("J P[" + std::to_string(n) + "] " + std::to_string(speed) + "% " +
                   (stop ? std::string("FINE") : "CNT" + std::to_string(cnt)) +
                   (p.timed ? " ACC" + std::to_string(percent(p.acceleration_fraction)) : "") +
                   "    ;");
      if (!wp.capture) continue;
      mn.push_back("  ! capture " + std::to_string(k++) + " ;");
      std::snprintf(buf, sizeof buf, "  WAIT %6.2f(sec) ;", t.settle);
      mn.push_back(buf);
      mn.push_back("  DO[" + std::to_string(t.output) + "]=PULSE," + fixed(t.pulse, 2) + "sec ;");
      if (t.wait > 0.0) {
        std::snprintf(buf, sizeof buf, "  WAIT %6.2f(sec) ;", t.wait);
        mn.push_back(buf);
      }
      if (t.done_input > 0) mn.push_back("  WAIT DI[" + std::to_string(t.done_input) + "]=ON    ;");
    }
  }

  std::ostringstream s;
  s << "/PROG  " << o.name << "\n";
  s << "/ATTR\n";
  s << "OWNER\t\t= MNEDITOR;\n";
  s << "COMMENT\t\t= \"Sightline\";\n";
  s << "PROG_SIZE\t= 0;\n";
  s << "CREATE\t\t= DATE 26-01-01  TIME 00:00:00;\n";
  s << "MODIFIED\t= DATE 26-01-01  TIME 00:00:00;\n";
  s << "FILE_NAME\t= ;\n";
  s << "VERSION\t\t= 0;\n";
  s << "LINE_COUNT\t= " << mn.size() << ";\n";
  s << "MEMORY_SIZE\t= 0;\n";
  s << "PROTECT\t\t= READ_WRITE;\n";
  s << "TCD:  STACK_SIZE\t= 0,\n";
  s << "      TASK_PRIORITY\t= 50,\n";
  s << "      TIME_SLICE\t= 0,\n";
  s << "      BUSY_LAMP_OFF\t= 0,\n";
  s << "      ABORT_REQUEST\t= 0,\n";
  s << "      PAUSE_REQUEST\t= 0;\n";
  s << "DEFAULT_GROUP\t= 1,*,*,*,*;\n";
  s << "CONTROL_CODE\t= 00000000 00000000;\n";
  s << "/MN\n";
  for (std::size_t i = 0; i < mn.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%4zu:", i + 1);
    s << buf << mn[i] << "\n";
  }
  s << "/POS\n";
  n = 0;
  for (const auto& leg : p.legs) {
    for (const auto& wp : leg) {
      const std::vector<double> d = controller_degrees(ControllerFamily::kFanuc, wp.joints);
      s << "P[" << ++n << "]{\n";
      s << "   GP1:\n";
      s << "\tUF : " << o.uframe << ", UT : " << o.utool << ",\t\n";
      for (int j = 0; j < 6; ++j) {
        std::snprintf(buf, sizeof buf, "J%d=%10s deg", j + 1, fixed(d[j], 3).c_str());
        s << (j % 3 == 0 ? "\t" : ",\t") << buf << (j == 2 ? ",\n" : j == 5 ? "\n" : "");
      }
      s << "};\n";
    }
  }
  s << "/END\n";
  return s.str();
}

std::filesystem::path write_tp_program(const std::filesystem::path& dir,
                                       const RobotProgram& program, const TpOptions& options) {
  const std::filesystem::path path = dir / (options.name + ".ls");
  std::string text;
  try {
    text = tp_program(program, options);
  } catch (const Error& e) {
    throw Error(with_file(path.string(), e.what()));
  }
  write_text_atomically(path, text);
  return path;
}

// ---------------------------------------------------------------------------------------------
// Dispatch.

std::vector<std::filesystem::path> write_robot_programs(const std::filesystem::path& dir,
                                                        const std::string& stem,
                                                        ControllerFamily family,
                                                        const std::vector<RobotProgram>& programs,
                                                        const CaptureTrigger& trigger) {
  if (programs.empty()) throw Error(with_file(dir.string(), "no robot programs to write"));
  switch (family) {
    case ControllerFamily::kAbb: {
      RapidOptions o;
      o.use_trigger = true;
      o.trigger = trigger;
      try {
        return write_rapid_modules(dir, programs, o);
      } catch (const Error& e) {
        const std::string what = e.what();
        if (what.find(dir.string()) != std::string::npos) throw;
        throw Error(with_file((dir / (programs[0].task + ".mod")).string(), what));
      }
    }
    case ControllerFamily::kKuka: {
      KrlOptions o;
      o.name = program_name(stem, 24, false);
      o.trigger = trigger;
      if (programs.size() != 1) {
        throw Error(with_file((dir / (o.name + ".src")).string(),
                              "KRL export: " + std::to_string(programs.size()) +
                                  " robot programs, a KUKA cell has one robot"));
      }
      return write_krl_program(dir, programs[0], o);
    }
    case ControllerFamily::kFanuc: {
      TpOptions o;
      o.name = program_name(stem, 36, true);
      o.trigger = trigger;
      if (programs.size() != 1) {
        throw Error(with_file((dir / (o.name + ".ls")).string(),
                              "TP export: " + std::to_string(programs.size()) +
                                  " robot programs, a FANUC cell has one robot"));
      }
      return {write_tp_program(dir, programs[0], o)};
    }
  }
  return {};
}

}  // namespace sightline::io
