// The generated RAPID text and CSV are parsed back here and compared with the inputs (degrees =
// rad2deg of the generated radians, structure and synchronization counted line by line).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "sightline/core/error.hpp"
#include "sightline/io/robot_programs.hpp"

namespace si = sightline::io;

namespace {

constexpr double kPi = 3.14159265358979323846;

si::RobotProgram make_program(const std::string& task, const std::vector<std::size_t>& sizes,
                              const std::vector<std::vector<bool>>& captures, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  si::RobotProgram p;
  p.task = task;
  double t = 0.0;
  for (std::size_t l = 0; l < sizes.size(); ++l) {
    std::vector<si::ProgramWaypoint> leg;
    for (std::size_t w = 0; w < sizes[l]; ++w) {
      si::ProgramWaypoint wp;
      for (int j = 0; j < 6; ++j) wp.joints.push_back(u(rng));
      wp.capture = captures[l][w];
      wp.time = t;
      t += 0.25;
      leg.push_back(wp);
    }
    p.legs.push_back(leg);
  }
  return p;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    const auto b = line.find_first_not_of(' ');
    out.push_back(b == std::string::npos ? "" : line.substr(b));
  }
  return out;
}

std::vector<double> numbers(const std::string& csv) {
  std::vector<double> v;
  std::istringstream in(csv);
  for (std::string tok; std::getline(in, tok, ',');) v.push_back(std::stod(tok));
  return v;
}

struct Parsed {
  std::string module;
  std::map<std::string, std::vector<double>> targets;  // name -> degrees
  std::vector<std::string> moves;                      // target names in order
  std::vector<std::string> zones;
  std::vector<std::string> syncs;   // syncident names in order
  std::vector<std::string> events;  // "move", "sync", "wait" in order
  std::size_t waits = 0;
};

// Parses the module and checks its MODULE / PROC / ENDPROC / ENDMODULE structure.
Parsed parse_rapid(const std::string& text) {
  Parsed r;
  const auto lines = lines_of(text);
  const std::regex module_re(R"(MODULE (\w+))");
  const std::regex target_re(
      R"(CONST jointtarget (\w+) := \[\[([^\]]*)\],\[9E9,9E9,9E9,9E9,9E9,9E9\]\];)");
  const std::regex move_re(R"(MoveAbsJ (\w+), v500, (\w+), tool0;)");
  const std::regex sync_re(R"(WaitSyncTask (\w+), sl_tasks;)");
  const std::regex wait_re(R"(WaitTime [0-9.]+;)");
  enum { kBefore, kDecl, kProc, kAfterProc, kEnd } state = kBefore;
  std::smatch m;
  for (const std::string& line : lines) {
    if (line.empty() || line[0] == '!') continue;
    switch (state) {
      case kBefore:
        EXPECT_TRUE(std::regex_match(line, m, module_re)) << line;
        r.module = m[1];
        state = kDecl;
        break;
      case kDecl:
        if (line == "PROC main()") {
          state = kProc;
        } else if (std::regex_match(line, m, target_re)) {
          EXPECT_EQ(r.targets.count(m[1]), 0u) << "duplicate " << m[1];
          r.targets[m[1]] = numbers(m[2]);
        } else {
          EXPECT_TRUE(line.rfind("PERS tasks sl_tasks{", 0) == 0 ||
                      line.rfind("VAR syncident ", 0) == 0)
              << line;
        }
        break;
      case kProc:
        if (line == "ENDPROC") {
          state = kAfterProc;
        } else if (std::regex_match(line, m, move_re)) {
          r.moves.push_back(m[1]);
          r.zones.push_back(m[2]);
          r.events.push_back("move");
        } else if (std::regex_match(line, m, sync_re)) {
          r.syncs.push_back(m[1]);
          r.events.push_back("sync");
        } else if (std::regex_match(line, wait_re)) {
          ++r.waits;
          r.events.push_back("wait");
        } else {
          ADD_FAILURE() << "unexpected line in PROC: " << line;
        }
        break;
      case kAfterProc:
        EXPECT_EQ(line, "ENDMODULE");
        state = kEnd;
        break;
      case kEnd:
        ADD_FAILURE() << "text after ENDMODULE: " << line;
    }
  }
  EXPECT_EQ(state, kEnd) << "incomplete module";
  return r;
}

// Every MoveAbsJ target is declared with rad2deg of the input, in waypoint order; fine at
// captures and at the end, z10 elsewhere.
void expect_moves_match(const Parsed& r, const si::RobotProgram& p) {
  std::size_t total = 0;
  for (const auto& leg : p.legs) total += leg.size();
  ASSERT_EQ(r.moves.size(), total);
  std::size_t i = 0;
  for (const auto& leg : p.legs) {
    for (const auto& wp : leg) {
      const auto it = r.targets.find(r.moves[i]);
      ASSERT_NE(it, r.targets.end()) << r.moves[i];
      ASSERT_EQ(it->second.size(), 6u);
      for (int j = 0; j < 6; ++j) EXPECT_NEAR(it->second[j], wp.joints[j] * 180.0 / kPi, 1e-6);
      EXPECT_EQ(r.zones[i], (wp.capture || i + 1 == total) ? "fine" : "z10") << i;
      ++i;
    }
  }
}

const std::vector<std::vector<bool>> kCaptures1{
    {false, false, true}, {true}, {false, true, false, true}};
const std::vector<std::vector<bool>> kCaptures2{
    {false, true}, {false, false, true}, {true, false}, {true}};

}  // namespace

TEST(RobotPrograms, MultiMoveModules) {
  const auto p1 = make_program("T_ROB1", {3, 1, 4}, kCaptures1, 1);
  const auto p2 = make_program("T_ROB2", {2, 3, 2, 1}, kCaptures2, 2);
  const auto modules = si::rapid_multimove_modules({p1, p2});
  ASSERT_EQ(modules.size(), 2u);
  const Parsed r1 = parse_rapid(modules[0]);
  const Parsed r2 = parse_rapid(modules[1]);
  EXPECT_EQ(r1.module, "SL_T_ROB1");
  EXPECT_EQ(r2.module, "SL_T_ROB2");
  expect_moves_match(r1, p1);
  expect_moves_match(r2, p2);
  // 4 captures: WaitSyncTask before and after each, same identifiers in the same order.
  EXPECT_EQ(r1.syncs.size(), 8u);
  EXPECT_EQ(r1.syncs, r2.syncs);
  // The scanner task waits for each capture between the two syncs; the part task does not.
  EXPECT_EQ(r1.waits, 4u);
  EXPECT_EQ(r2.waits, 0u);
  // Each "in" sync directly follows a move (the capture stop); sync pairs alternate in/out.
  for (std::size_t i = 0; i < r1.events.size(); ++i) {
    if (r1.events[i] == "sync" && (i == 0 || r1.events[i - 1] == "move")) {
      ASSERT_LT(i + 2, r1.events.size() + 1);
      EXPECT_EQ(r1.events[i + 1], "wait");
      EXPECT_EQ(r1.events[i + 2], "sync");
    }
  }
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(r1.syncs[2 * k], "sl_sync" + std::to_string(k) + "_in");
    EXPECT_EQ(r1.syncs[2 * k + 1], "sl_sync" + std::to_string(k) + "_out");
  }
  EXPECT_NE(modules[0].find("PERS tasks sl_tasks{2} := [[\"T_ROB1\"],[\"T_ROB2\"]];"),
            std::string::npos);
}

TEST(RobotPrograms, SingleArm) {
  const auto p1 = make_program("T_ROB1", {3, 1, 4}, kCaptures1, 3);
  si::RapidOptions o;
  o.capture_wait = 0.5;
  const Parsed r = parse_rapid(si::rapid_module(p1, o));
  expect_moves_match(r, p1);
  EXPECT_TRUE(r.syncs.empty());
  EXPECT_EQ(r.waits, 4u);
}

TEST(RobotPrograms, RejectsBadInput) {
  auto p1 = make_program("T_ROB1", {3, 1, 4}, kCaptures1, 1);
  const auto p2 = make_program("T_ROB2", {3, 1, 4}, kCaptures1, 2);
  auto fewer = p2;
  fewer.legs[0][2].capture = false;
  EXPECT_THROW((void)si::rapid_multimove_modules({p1, fewer}), sightline::Error);
  EXPECT_THROW((void)si::rapid_multimove_modules({p1, p1}), sightline::Error);
  EXPECT_THROW((void)si::rapid_multimove_modules({p1}), sightline::Error);
  auto five = p1;
  five.legs[1][0].joints.pop_back();
  EXPECT_THROW((void)si::rapid_module(five), sightline::Error);
  auto bad_name = p1;
  bad_name.task = "T ROB1";
  EXPECT_THROW((void)si::rapid_module(bad_name), sightline::Error);
  si::RapidOptions o;
  o.capture_wait = -1;
  EXPECT_FALSE(o.validate().empty());
}

TEST(RobotPrograms, TrajectoryCsv) {
  const auto p1 = make_program("T_ROB1", {3, 1, 4}, kCaptures1, 1);
  const auto p2 = make_program("T_ROB2", {2, 3, 2, 1}, kCaptures2, 2);
  const auto lines = lines_of(si::trajectory_csv({p1, p2}));
  ASSERT_EQ(lines.size(), 1u + 8u + 8u);
  EXPECT_EQ(lines[0],
            "robot,time_s,leg,waypoint,capture,j1_deg,j2_deg,j3_deg,j4_deg,j5_deg,j6_deg");
  std::size_t row = 1;
  for (const auto* p : {&p1, &p2}) {
    for (std::size_t l = 0; l < p->legs.size(); ++l) {
      for (std::size_t w = 0; w < p->legs[l].size(); ++w, ++row) {
        const std::string& line = lines[row];
        const auto comma = line.find(',');
        EXPECT_EQ(line.substr(0, comma), p->task);
        const auto v = numbers(line.substr(comma + 1));
        ASSERT_EQ(v.size(), 10u);
        EXPECT_NEAR(v[0], p->legs[l][w].time, 1e-6);
        EXPECT_EQ(v[1], static_cast<double>(l));
        EXPECT_EQ(v[2], static_cast<double>(w));
        EXPECT_EQ(v[3], p->legs[l][w].capture ? 1.0 : 0.0);
        for (int j = 0; j < 6; ++j)
          EXPECT_NEAR(v[4 + j], p->legs[l][w].joints[j] * 180.0 / kPi, 1e-6);
      }
    }
  }
}

TEST(RobotPrograms, WritesFiles) {
  const auto dir =
      std::filesystem::temp_directory_path() /
      ("sightline_programs_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
       "_" + std::to_string(std::random_device{}()));
  std::filesystem::create_directories(dir);
  const auto p1 = make_program("T_ROB1", {3, 1, 4}, kCaptures1, 1);
  const auto p2 = make_program("T_ROB2", {2, 3, 2, 1}, kCaptures2, 2);
  const auto paths = si::write_rapid_modules(dir, {p1, p2});
  ASSERT_EQ(paths.size(), 2u);
  EXPECT_EQ(paths[0], dir / "T_ROB1.mod");
  const auto modules = si::rapid_multimove_modules({p1, p2});
  for (std::size_t i = 0; i < 2; ++i) {
    std::ifstream in(paths[i]);
    std::stringstream ss;
    ss << in.rdbuf();
    EXPECT_EQ(ss.str(), modules[i]);
  }
  si::write_trajectory_csv(dir / "traj.csv", {p1, p2});
  std::ifstream in(dir / "traj.csv");
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), si::trajectory_csv({p1, p2}));
  // Unwritable target: Error naming the file.
  EXPECT_THROW(si::write_trajectory_csv(dir / "missing_dir" / "t.csv", {p1}), sightline::Error);
  std::filesystem::remove_all(dir);
}

TEST(RobotPrograms, ExternalAxisGoesToEaxInDegrees) {
  sightline::io::RobotProgram p;
  p.task = "T_ROB1";
  sightline::io::ProgramWaypoint a, b;
  a.joints = {0, 0, 0, 0, 0, 0};
  a.external = {0.5};
  b.joints = {0.1, 0.2, 0.3, 0.4, 0.5, 0.6};
  b.external = {-1.0};
  b.capture = true;
  p.legs = {{a, b}};
  const std::string text = sightline::io::rapid_module(p);
  EXPECT_NE(text.find("],[28.647890,9E9,9E9,9E9,9E9,9E9]]"), std::string::npos) << text;
  EXPECT_NE(text.find("],[-57.295780,9E9,9E9,9E9,9E9,9E9]]"), std::string::npos) << text;
  b.external = {1, 2, 3, 4, 5, 6, 7};
  p.legs = {{a, b}};
  EXPECT_THROW((void)sightline::io::rapid_module(p), sightline::Error);
}
